#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/ActivationCriterion.h>

using namespace visp_active;

TEST(ActivationCriterion, ExcitationPredictsTheCriticallyDampedResidual)
{
  // Constant sigma: Phi = sqrt(alpha) sigma t, so the indicator after t is (1 + w t) e^{-w t}
  // and the switch-off time solves (1 + w t) e^{-w t} = threshold.
  const double alpha = 400, sigma = 0.5, dt = 1e-4, w = std::sqrt(alpha) * sigma;
  ActivationCriterion crit(ActivationCriterion::Mode::Excitation, 0.01, alpha);
  const vpColVector sigma2(4, sigma * sigma);
  double tOff = -1;
  for (int k = 0; k < 100000 && tOff < 0; ++k)
    if (!crit.update(sigma2, dt))
      tOff = k * dt;
  double tExpected = 0; // bisection of (1 + w t) e^{-w t} = 0.01
  for (double lo = 0, hi = 10; hi - lo > 1e-12; tExpected = (lo + hi) / 2)
    ((1 + w * (lo + hi) / 2) * std::exp(-w * (lo + hi) / 2) > 0.01 ? lo : hi) = (lo + hi) / 2;
  EXPECT_NEAR(tOff, tExpected, 1.5 * dt); // decided on the accumulated excitation: within a step
  EXPECT_FALSE(crit.update(sigma2, dt)) << "excitation only grows: once off, stays off";
}

TEST(ActivationCriterion, OracleFollowsTheRelativeError)
{
  ActivationCriterion crit(ActivationCriterion::Mode::Oracle, 0.05, 500);
  const vpColVector chi(4, 2.0), sigma2(4, 0.0);
  EXPECT_TRUE(crit.update(sigma2, 1e-3, chi, chi * 0.9));
  EXPECT_NEAR(crit.indicator(), 0.1, 1e-15);
  EXPECT_FALSE(crit.update(sigma2, 1e-3, chi, chi * 0.99));
  EXPECT_TRUE(crit.update(sigma2, 1e-3, chi, chi * 1.2)) << "back on when the error grows";
  EXPECT_THROW(crit.update(sigma2, 1e-3), std::invalid_argument);
}

TEST(ActivationCriterion, NamesRoundTripAndBadInputIsRejected)
{
  for (auto m : {ActivationCriterion::Mode::Excitation, ActivationCriterion::Mode::Oracle,
                 ActivationCriterion::Mode::Always})
    EXPECT_EQ(ActivationCriterion::modeFromName(ActivationCriterion::modeName(m)), m);
  EXPECT_THROW(ActivationCriterion::modeFromName("sometimes"), std::invalid_argument);
  EXPECT_THROW(ActivationCriterion(ActivationCriterion::Mode::Excitation, 1.5, 500), std::invalid_argument);
  EXPECT_THROW(ActivationCriterion(ActivationCriterion::Mode::Excitation, 0.01, -5), std::invalid_argument);
}
