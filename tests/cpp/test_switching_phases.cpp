#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/SwitchingPhases.h>

using namespace visp_active;

namespace
{
// Two features, L = identity on the first two axes of a 3-D error space padded to 6 columns.
vpMatrix rangeOnFirstTwo()
{
  vpMatrix L(3, 6, 0.0);
  L[0][0] = L[1][1] = 1;
  return L;
}
vpColVector vec(double a, double b, double c)
{
  vpColVector v(3);
  v[0] = a;
  v[1] = b;
  v[2] = c;
  return v;
}
} // namespace

TEST(SwitchingPhases, NormThenAlignThenClassical)
{
  SwitchingPhases sw(0.05, 0.05, 0.01);
  const vpMatrix L = rangeOnFirstTwo();
  EXPECT_EQ(sw.update(0.0, vec(0.1, 0, 0), vec(0, 1, 0), L), Phase::Norm);
  EXPECT_EQ(sw.update(1.0, vec(0.04, 0, 0), vec(0, 1, 0), L), Phase::Align); // e' orthogonal to e
  EXPECT_DOUBLE_EQ(sw.switchTime(), 1.0);
  EXPECT_EQ(sw.update(1.5, vec(0.03, 0, 0), vec(-1, 0.04, 0), L), Phase::Classical); // |e_perp| = 0.04 |e'|
  EXPECT_DOUBLE_EQ(sw.classicalTime(), 1.5);
  EXPECT_FALSE(sw.alignmentForced());
  EXPECT_EQ(sw.update(2.0, vec(0.1, 0, 0), vec(0, 1, 0), L), Phase::Classical) << "no way back";
}

TEST(SwitchingPhases, AlignmentToleranceAddsTheUnreachablePart)
{
  // e has a component outside the range of L: the best reachable |e_perp| / |e'| is its sine.
  const vpMatrix L = rangeOnFirstTwo();
  const vpColVector e = vec(0.03, 0, 0.03);
  EXPECT_NEAR(SwitchingPhases::unreachableFraction(e, L), std::sqrt(0.5), 1e-12);
  SwitchingPhases sw(0.05, 0.05, 0.01);
  EXPECT_EQ(sw.update(0, e, vec(-1, 0, 0), L), Phase::Classical) << "e' = best reachable direction";
}

TEST(SwitchingPhases, SafeguardBelowTheFloor)
{
  SwitchingPhases sw(0.05, 0.05, 0.01);
  const vpMatrix L = rangeOnFirstTwo();
  sw.update(0, vec(0.04, 0, 0), vec(0, 1, 0), L);
  EXPECT_EQ(sw.update(1, vec(0.005, 0, 0), vec(0, 1, 0), L), Phase::Classical);
  EXPECT_TRUE(sw.alignmentForced());
}

TEST(SwitchingPhases, RejectsBadThresholds)
{
  EXPECT_THROW(SwitchingPhases(0, 0.05, 0.01), std::invalid_argument);
  EXPECT_THROW(SwitchingPhases(0.05, 1.5, 0.01), std::invalid_argument);
  EXPECT_THROW(SwitchingPhases(0.05, 0.05, 0.06), std::invalid_argument);
}
