// The control step allocates nothing once its buffers are sized (issue 11): malloc, calloc and
// realloc, which ViSP's vpArray2D and operator new both end in, are counted over whole runs.
// glibc only (its __libc_* entry points), and not under AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <cstddef>

#include <visp_active/simulation/CaseSimulation.h>

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define VISP_ACTIVE_COUNT_ALLOCATIONS 1
namespace
{
unsigned long g_allocations = 0; // the tests are single-threaded
} // namespace
extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void __libc_free(void *);
void *malloc(size_t n)
{
  ++g_allocations;
  return __libc_malloc(n);
}
void *calloc(size_t count, size_t n)
{
  ++g_allocations;
  return __libc_calloc(count, n);
}
void *realloc(void *p, size_t n)
{
  ++g_allocations;
  return __libc_realloc(p, n);
}
void free(void *p) { __libc_free(p); }
}
#endif

using namespace visp_active;

#ifdef VISP_ACTIVE_COUNT_ALLOCATIONS
namespace
{
/*! Heap allocations in the steps of a whole run of case c, the first (which sizes the buffers at
    the first measurement) and the last (which writes the status messages) excepted. */
unsigned long allocationsInSteps(Case c, unsigned int recordEvery, unsigned long &steps)
{
  Scenario sc;
  sc.recordEvery = recordEvery;
  CaseSimulation sim{sc, c};
  EXPECT_TRUE(sim.step());
  unsigned long inSteps = 0;
  steps = 0;
  for (;;) {
    const unsigned long before = g_allocations;
    if (!sim.step())
      break;
    inSteps += g_allocations - before;
    ++steps;
  }
  EXPECT_EQ(sim.log().status, "completed") << caseName(c);
  return inSteps;
}
} // namespace
#endif

TEST(AllocationFree, TheStepsOfAWholeRunAllocateNothing)
{
#ifndef VISP_ACTIVE_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocations are counted with glibc and without AddressSanitizer only";
#else
  // The default scenario: case 1 goes through the norm law with the active term, the alignment and
  // the classical law; the others run law (3) with their depth source. Metrics only, as studies run.
  for (Case c : {Case::Active, Case::Observer, Case::Constant, Case::Truth}) {
    unsigned long steps = 0;
    const unsigned long allocations = allocationsInSteps(c, 0, steps);
    EXPECT_EQ(allocations, 0u) << caseName(c) << ": heap allocations in " << steps << " steps";
    EXPECT_GT(steps, 10000u) << caseName(c) << ": the whole 12 s run";
  }
  const unsigned long before = g_allocations;
  CaseSimulation sim{Scenario(), Case::Active};
  EXPECT_GT(g_allocations, before) << "the counter sees allocations (the constructor's)";
#endif
}

TEST(AllocationFree, RecordingAddsOnlyThePoseConversion)
{
#ifndef VISP_ACTIVE_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocations are counted with glibc and without AddressSanitizer only";
#else
  // The time series are reserved for the whole run; each recorded pose goes through
  // vpThetaUVector::buildFrom, which returns a copy: two small blocks per sample, nothing else.
  unsigned long steps = 0;
  const unsigned long everyStep = allocationsInSteps(Case::Active, 1, steps);
  EXPECT_EQ(everyStep, 2 * steps);
  const unsigned long every100 = allocationsInSteps(Case::Active, 100, steps);
  EXPECT_EQ(every100, 2 * (steps / 100)) << "samples at k = 100, 200, ... among the steps k = 1 ... " << steps;
#endif
}
