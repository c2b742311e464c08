#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <visp_active/simulation/CaseMetrics.h>
#include <visp_active/simulation/CaseSimulation.h>

using namespace visp_active;

namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/*! The first time of the series at which pred holds, NaN if never. */
template <typename Pred> double firstTime(const CaseLog &log, Pred pred)
{
  for (size_t k = 0; k < log.size(); ++k)
    if (pred(k))
      return log.t[k];
  return kNaN;
}

void expectSame(double a, double b, const char *what)
{
  if (std::isnan(b))
    EXPECT_TRUE(std::isnan(a)) << what;
  else
    EXPECT_EQ(a, b) << what; // the same samples, the same operations
}
} // namespace

TEST(CaseMetrics, AccumulatedFiguresAreThoseOfTheWholeSeries)
{
  for (Case c : {Case::Active, Case::Observer, Case::Truth}) {
    Scenario sc;
    CaseSimulation sim(sc, c);
    const CaseLog &log = sim.run();
    const CaseMetrics &m = log.metrics;
    const double nu0 = log.nu[0], z0 = log.zNorm[0];
    expectSame(m.nu0, nu0, "nu0");
    expectSame(m.nuFinal, log.nu.back(), "nu_final");
    expectSame(m.tNu1pct, firstTime(log, [&](size_t k) { return log.nu[k] < 0.01 * nu0; }), "t_nu_1pct");
    expectSame(m.zFinal, log.zNorm.back(), "z_final");
    expectSame(m.tZ10pct, z0 == 0 ? 0 : firstTime(log, [&](size_t k) { return log.zNorm[k] < 0.1 * z0; }), "t_z_10pct");
    expectSame(m.z3s, log.zNorm[3000], "z at 3 s");
    double vMax = 0, wMax = 0;
    for (size_t k = 0; k < log.size(); ++k) {
      const double *u = &log.u[6 * k];
      vMax = std::max(vMax, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
      wMax = std::max(wMax, std::sqrt(u[3] * u[3] + u[4] * u[4] + u[5] * u[5]));
    }
    expectSame(m.vMax, vMax, "v_max");
    expectSame(m.wMax, wMax, "w_max");
    const size_t last = log.size() - 1, first = last - 4000; // 4 s at 1 ms
    expectSame(m.nuDecayRate, -std::log(log.nu[last] / log.nu[first]) / (log.t[last] - log.t[first]), "rate");
    EXPECT_FALSE(m.earlyStop);
    // nu after the norm phase, from the whole series as sweep.check_claims reads it
    size_t k0 = 0;
    while (k0 < log.size() && log.phase[k0] == static_cast<int>(Phase::Norm))
      ++k0;
    bool monotone = k0 < log.size();
    for (size_t k = k0 + 1; k < log.size(); ++k)
      monotone = monotone && log.nu[k] <= log.nu[k - 1];
    EXPECT_EQ(m.nuMonotoneAfterNorm, monotone) << "case " << static_cast<int>(c);
    double lowest = k0 < log.size() ? log.nu[k0] : kNaN, rise = k0 < log.size() ? 0 : kNaN;
    for (size_t k = k0 + 1; k < log.size(); ++k) {
      lowest = std::min(lowest, log.nu[k]);
      rise = std::max(rise, log.nu[k] - lowest);
    }
    expectSame(m.nuRiseAfterNorm, rise, "nu_rise_after_norm");
    expectSame(m.tNuReached, m.tNu1pct, "t_nu_reached with exact features (nu_floor 0)");
  }
}

TEST(CaseMetrics, NuMonotoneAfterNormFollowsEveryStepFromTheFirstOutsideTheNormPhase)
{
  const vpColVector u(6, 0.0);
  CaseMetrics rising; // falls in the norm phase, rises once after it
  rising.add(0.0, 3.0, 3.0, 1.0, true, u, true);
  rising.add(0.1, 4.0, 4.0, 1.0, true, u, true); // a rise inside law (4) does not count
  EXPECT_FALSE(rising.nuMonotoneAfterNorm) << "the norm phase has not ended";
  rising.add(0.2, 2.0, 2.0, 1.0, false, u, false);
  EXPECT_TRUE(rising.nuMonotoneAfterNorm);
  rising.add(0.3, 1.0, 1.0, 1.0, false, u, true); // back in the norm phase: still followed
  rising.add(0.4, 1.0, 1.0, 1.0, false, u, false); // equal is not a rise
  EXPECT_TRUE(rising.nuMonotoneAfterNorm);
  rising.add(0.5, 1.5, 1.5, 1.0, false, u, false);
  EXPECT_FALSE(rising.nuMonotoneAfterNorm);
  rising.add(0.6, 0.5, 0.5, 1.0, false, u, false);
  EXPECT_FALSE(rising.nuMonotoneAfterNorm) << "a rise is for good";
  CaseMetrics unmeasured;
  unmeasured.add(0.0, 2.0, 2.0, 1.0, false, u, false);
  unmeasured.add(0.1, kNaN, 2.0, 1.0, false, u, false);
  EXPECT_FALSE(unmeasured.nuMonotoneAfterNorm) << "a step without a measured nu";
}

TEST(CaseMetrics, NuRiseAfterNormIsTheLargestRiseAboveTheLowestNuSince)
{
  const vpColVector u(6, 0.0);
  CaseMetrics m;
  m.add(0.0, 3.0, 3.0, 1.0, true, u, true);
  m.add(0.1, 4.0, 4.0, 1.0, true, u, true); // a rise inside law (4) does not count
  EXPECT_TRUE(std::isnan(m.nuRiseAfterNorm)) << "the norm phase has not ended";
  m.add(0.2, 2.0, 2.0, 1.0, false, u, false);
  EXPECT_EQ(m.nuRiseAfterNorm, 0.0);
  m.add(0.3, 1.0, 1.0, 1.0, false, u, false);
  m.add(0.4, 1.25, 1.0, 1.0, false, u, false); // 0.25 above the lowest, 1
  m.add(0.5, 0.5, 0.5, 1.0, false, u, false);
  m.add(0.6, 0.875, 0.5, 1.0, false, u, false); // 0.375 above the lowest, now 0.5
  m.add(0.7, 0.75, 0.5, 1.0, false, u, false);  // below the last, still 0.25 above the lowest
  EXPECT_EQ(m.nuRiseAfterNorm, 0.375);
  EXPECT_FALSE(m.nuMonotoneAfterNorm);
  CaseMetrics falling;
  for (int k = 0; k < 5; ++k)
    falling.add(0.1 * k, 5.0 - k, 5.0 - k, 1.0, false, u, false);
  EXPECT_EQ(falling.nuRiseAfterNorm, 0.0) << "monotone: no rise";
  EXPECT_TRUE(falling.nuMonotoneAfterNorm);
  falling.add(0.5, kNaN, 1.0, 1.0, false, u, false);
  falling.add(0.6, 0.5, 0.5, 1.0, false, u, false);
  EXPECT_TRUE(std::isnan(falling.nuRiseAfterNorm)) << "a step without a measured nu: not known, for good";
}

TEST(CaseMetrics, TNuReachedIsTNu1pctUnlessTheFloorsBandLiesAbove)
{
  const vpColVector u(6, 0.0);
  for (double floor : {0.0, 0.01}) { // band 0 or 0.03 against 1 % of nu0 = 0.02
    CaseMetrics m;
    m.nuFloor = floor;
    const double nus[] = {2.0, 0.5, 0.025, 0.015, 0.001};
    for (int k = 0; k < 5; ++k)
      m.add(0.1 * k, nus[k], nus[k], 1.0, false, u, false);
    EXPECT_DOUBLE_EQ(m.tNu1pct, 0.3);
    EXPECT_DOUBLE_EQ(m.tNuReached, floor > 0 ? 0.2 : 0.3) << "floor " << floor;
  }
}

TEST(CaseMetrics, MetricsOnlyRunsKeepNoSeriesAndTheSameFigures)
{
  Scenario sc;
  CaseSimulation full(sc, Case::Active);
  sc.recordEvery = 0;
  CaseSimulation lean(sc, Case::Active);
  const CaseLog &a = full.run(), &b = lean.run();
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.u.size(), 0u);
  EXPECT_EQ(a.metrics.tNu1pct, b.metrics.tNu1pct);
  EXPECT_EQ(a.metrics.zFinal, b.metrics.zFinal);
  EXPECT_EQ(a.metrics.nuDecayRate, b.metrics.nuDecayRate);
  sc.recordEvery = 10;
  CaseSimulation sparse(sc, Case::Active);
  const CaseLog &d = sparse.run();
  ASSERT_EQ(d.size(), a.size() / 10 + 1);
  EXPECT_EQ(d.nu[7], a.nu[70]);
}

TEST(CaseMetrics, EarlyStopKeepsEveryTimeMetricOfAConvergedRun)
{
  // Each case converges well before 12 s; stopped once settled, its time metrics and maxima are
  // those of the full run, and the final values, marked, are those at the stop.
  for (Case c : {Case::Active, Case::Observer, Case::Constant, Case::Truth}) {
    Scenario sc;
    CaseSimulation full(sc, c);
    sc.earlyStop = true;
    sc.recordEvery = 0;
    CaseSimulation early(sc, c);
    const CaseLog &log = full.run();
    const CaseMetrics &a = log.metrics, &b = early.run().metrics;
    ASSERT_TRUE(b.earlyStop) << caseName(c);
    EXPECT_LT(b.tEnd, 10.0) << caseName(c);
    EXPECT_EQ(early.log().status, "completed");
    expectSame(b.tNu1pct, a.tNu1pct, "t_nu_1pct");
    expectSame(b.tZ10pct, a.tZ10pct, "t_z_10pct");
    expectSame(b.tZ20pct, a.tZ20pct, "t_z_20pct");
    expectSame(b.z3s, a.z3s, "z_3s");
    expectSame(b.tActiveEnd, a.tActiveEnd, "t_active_end");
    EXPECT_EQ(b.vMax, a.vMax);
    EXPECT_EQ(b.wMax, a.wMax);
    EXPECT_LE(b.nuFinal, sc.stopTolerance * b.nu0);
    const size_t k = static_cast<size_t>(std::lround(b.tEnd / sc.dt)); // the final values are at the stop
    EXPECT_EQ(b.nuFinal, log.nu[k]);
    EXPECT_EQ(b.zFinal, log.zNorm[k]);
  }
}
