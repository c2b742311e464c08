#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <visp_active/core/SwitchingPhases.h>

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

TEST(SwitchingPhases, NormWhileActiveThenAlignThenClassical)
{
  SwitchingPhases sw(0.02, 0.05, 0.01, true);
  const vpMatrix L = rangeOnFirstTwo();
  EXPECT_EQ(sw.update(0.0, vec(0.1, 0, 0), vec(-0.1, 1, 0), L, true), Phase::Norm);
  EXPECT_EQ(sw.update(0.5, vec(0.09, 0, 0), vec(0.1, 1, 0), L, false), Phase::Norm)
      << "off, but nu increases: the alignment would start from a rising nu";
  EXPECT_EQ(sw.update(1.0, vec(0.08, 0, 0), vec(-0.1, 1, 0), L, false), Phase::Align);
  EXPECT_DOUBLE_EQ(sw.switchTime(), 1.0);
  EXPECT_EQ(sw.update(1.5, vec(0.06, 0, 0), vec(-1, 0.04, 0), L, false), Phase::Classical); // |e_perp| = 0.04 |e'|
  EXPECT_DOUBLE_EQ(sw.classicalTime(), 1.5);
  EXPECT_FALSE(sw.alignmentForced());
  EXPECT_EQ(sw.update(2.0, vec(0.1, 0, 0), vec(0, 1, 0), L, false), Phase::Classical) << "stays while off";
}

TEST(SwitchingPhases, BackToTheNormLawWhenTheOptimisationTurnsOnAgain)
{
  SwitchingPhases sw(0.02, 0.05, 0.01, true);
  const vpMatrix L = rangeOnFirstTwo();
  sw.update(0.0, vec(0.1, 0, 0), vec(-1, 0, 0), L, false);
  ASSERT_EQ(sw.update(0.1, vec(0.09, 0, 0), vec(-1, 0, 0), L, false), Phase::Classical);
  EXPECT_EQ(sw.update(6.0, vec(0.015, 0, 0), vec(0, 0, 0), L, true), Phase::Classical)
      << "below nu_s the norm law is not used";
  EXPECT_EQ(sw.update(6.1, vec(0.047, 0, 0), vec(0, 0, 0), L, true), Phase::Norm);
  EXPECT_EQ(sw.reentries(), 1u);
  EXPECT_DOUBLE_EQ(sw.switchTime(), 0.0) << "the first switch is kept";
}

TEST(SwitchingPhases, IdleNormLawUntilNuSwitchWithoutAlignWhenInactive)
{
  SwitchingPhases sw(0.05, 0.05, 0.01, false);
  const vpMatrix L = rangeOnFirstTwo();
  EXPECT_EQ(sw.update(0, vec(0.1, 0, 0), vec(-1, 0, 0), L, false), Phase::Norm);
  EXPECT_EQ(sw.update(1, vec(0.04, 0, 0), vec(0, 1, 0), L, false), Phase::Align); // e' orthogonal to e
}

TEST(SwitchingPhases, AlignmentToleranceAddsTheUnreachablePart)
{
  // e has a component outside the range of L: the best reachable |e_perp| / |e'| is its sine.
  const vpMatrix L = rangeOnFirstTwo();
  const vpColVector e = vec(0.03, 0, 0.03);
  EXPECT_NEAR(SwitchingPhases::unreachableFraction(e, L), std::sqrt(0.5), 1e-12);
  SwitchingPhases sw(0.05, 0.05, 0.01, true);
  EXPECT_EQ(sw.update(0, e, vec(-1, 0, 0), L, false), Phase::Classical) << "e' = best reachable direction";
}

TEST(SwitchingPhases, UnreachableFractionAgreesWithViSPsPseudoInverse)
{
  // The residual of L c = e from the normal equations against ViSP's SVD: cond(L)^2 eps ~ 1e-10
  // apart at most, on a fraction of order 0.1; 1e-9.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (unsigned int trial = 0; trial < 20; ++trial) {
    vpMatrix L(8, 6);
    vpColVector e(8);
    for (unsigned int i = 0; i < L.size(); ++i)
      L.data[i] = uni(rng);
    for (unsigned int r = 0; r < 8; ++r)
      e[r] = uni(rng);
    const double expected = (e - L * (L.pseudoInverse() * e)).frobeniusNorm() / e.frobeniusNorm();
    EXPECT_NEAR(SwitchingPhases::unreachableFraction(e, L), expected, 1e-9) << "trial " << trial;
  }
}

TEST(SwitchingPhases, SafeguardBelowTheFloor)
{
  SwitchingPhases sw(0.05, 0.05, 0.01, true);
  const vpMatrix L = rangeOnFirstTwo();
  sw.update(0, vec(0.04, 0, 0), vec(0, 1, 0), L, true);
  EXPECT_EQ(sw.update(1, vec(0.005, 0, 0), vec(0, 1, 0), L, true), Phase::Classical);
  EXPECT_TRUE(sw.alignmentForced());
}

TEST(SwitchingPhases, RejectsBadThresholds)
{
  EXPECT_THROW(SwitchingPhases(0, 0.05, 0.01, true), std::invalid_argument);
  EXPECT_THROW(SwitchingPhases(0.05, 1.5, 0.01, true), std::invalid_argument);
  EXPECT_THROW(SwitchingPhases(0.05, 0.05, 0.06, true), std::invalid_argument);
}

TEST(SwitchingPhases, TakesItsThresholdsFromServoSettings)
{
  // One source for the defaults: the switching.* fields of ServoSettings, whatever they are.
  ServoSettings settings;
  settings.nuSwitch = 0.07;
  settings.alignRatio = 0.2;
  settings.nuFloor = 0.03;
  settings.alignWhenInactive = !ServoSettings().alignWhenInactive;
  const SwitchingPhases sw(settings);
  EXPECT_EQ(sw.nuSwitch(), 0.07);
  EXPECT_EQ(sw.alignRatio(), 0.2);
  EXPECT_EQ(sw.nuFloor(), 0.03);
  EXPECT_EQ(sw.alignWhenInactive(), settings.alignWhenInactive);
}
