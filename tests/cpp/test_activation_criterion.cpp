#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/ActivationCriterion.h>
#include <visp_active/Observer.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
using Mode = ActivationCriterion::Mode;
const vpColVector kNoInnovation(8, 0.0), kChiHat(4, 2.0);
} // namespace

TEST(ActivationCriterion, ExcitationPredictsTheCriticallyDampedResidual)
{
  // Constant sigma: Phi = sqrt(alpha) sigma t, so the indicator after t is (1 + w t) e^{-w t}
  // and the switch-off time solves (1 + w t) e^{-w t} = threshold_off.
  const double alpha = 400, sigma = 0.5, dt = 1e-4, w = std::sqrt(alpha) * sigma;
  ActivationCriterion crit(Mode::Excitation, 0.1, 0.01, alpha);
  const vpColVector sigma2(4, sigma * sigma);
  double tOff = -1;
  for (int k = 0; k < 100000 && tOff < 0; ++k)
    if (!crit.update(sigma2, kNoInnovation, kChiHat, dt))
      tOff = k * dt;
  double tExpected = 0; // bisection of (1 + w t) e^{-w t} = 0.01
  for (double lo = 0, hi = 10; hi - lo > 1e-12; tExpected = (lo + hi) / 2)
    ((1 + w * (lo + hi) / 2) * std::exp(-w * (lo + hi) / 2) > 0.01 ? lo : hi) = (lo + hi) / 2;
  EXPECT_NEAR(tOff, tExpected, 1.5 * dt); // decided on the accumulated excitation: within a step
  EXPECT_FALSE(crit.update(sigma2, kNoInnovation, kChiHat, dt)) << "no innovation: the estimate stays good";
}

TEST(ActivationCriterion, IndicatorAndErrorEstimateFollowTheObserversActualError)
{
  // The closed-form case of the observer (constant lateral excitation, chi constant): the actual
  // relative error of point i is z_i(t) / z_i(0) = (1 + w t) e^{-w t}, which the indicator predicts
  // from sigma alone; the innovation xi_i settles along Omega_i at z_i / sqrt(alpha), so the error
  // estimate sqrt(alpha) |xi_i| / chi_hat_i approaches the actual |z_i| / chi_hat_i (its ratio is
  // Phi / (1 + Phi) from xi(0) = 0). Tolerances: the O(dt) Euler error of the observer, 2 % here.
  Scene scene(4, 7);
  scene.u = vpColVector(6, 0.0);
  scene.u[0] = 0.12;
  scene.u[1] = -0.05;
  const double alpha = 500, dt = 1e-4;
  const vpColVector chi = scene.chi();
  Observer obs(alpha, 1.0);
  obs.initialize(scene.s(), chi * 0.6);
  ActivationCriterion crit(Mode::Excitation, 0.99, 0.01, alpha);
  double worstPrediction = 0, worstEstimate = 0;
  for (int k = 0; k * dt < 1.0; ++k) {
    const double t = k * dt;
    obs.computeDerivatives(scene.s(t), scene.u);
    crit.update(obs.sigmaSquared(), obs.xi(), obs.chiHat(), dt);
    double actual = 0, estimate = 0;
    for (unsigned int i = 0; i < 4; ++i) {
      actual = std::max(actual, std::abs(chi[i] - obs.chiHat()[i]) / std::abs(chi[i] * 0.4));
      estimate = std::max(estimate, std::abs(chi[i] - obs.chiHat()[i]) / obs.chiHat()[i]);
    }
    worstPrediction = std::max(worstPrediction, std::abs(crit.indicator() - actual));
    const double w = std::sqrt(alpha) * std::hypot(scene.u[0], scene.u[1]), phi = w * t;
    if (phi > 1 && estimate > 1e-3)
      worstEstimate = std::max(worstEstimate, std::abs(crit.errorEstimate() / estimate - phi / (1 + phi)));
    obs.integrate(dt);
  }
  EXPECT_LT(worstPrediction, 0.02);
  EXPECT_LT(worstEstimate, 0.02);
}

TEST(ActivationCriterion, ExcitationTurnsBackOnWhenTheInnovationShowsAPoorEstimate)
{
  const double alpha = 400;
  ActivationCriterion crit(Mode::Excitation, 0.1, 0.01, alpha);
  const vpColVector sigma2(4, 0.25);
  while (crit.update(sigma2, kNoInnovation, kChiHat, 1e-3)) {
  }
  vpColVector xi(8, 0.0);
  xi[2] = 0.05 * 2.0 / std::sqrt(alpha); // an estimated 5 % error: below threshold_on
  EXPECT_FALSE(crit.update(sigma2, xi, kChiHat, 1e-3)) << "hysteresis: 5 % is between off and on";
  xi[2] = 0.2 * 2.0 / std::sqrt(alpha); // 20 %
  EXPECT_TRUE(crit.update(sigma2, xi, kChiHat, 1e-3));
  EXPECT_NEAR(crit.errorEstimate(), 0.2, 1e-12);
  EXPECT_EQ(crit.indicator(), 1.0) << "the predicted decay restarts";
  EXPECT_EQ(crit.reactivations(), 1u);
}

TEST(ActivationCriterion, OracleHasHysteresis)
{
  ActivationCriterion crit(Mode::Oracle, 0.1, 0.01, 500);
  const vpColVector chi(4, 2.0), sigma2(4, 0.0);
  EXPECT_TRUE(crit.update(sigma2, kNoInnovation, chi * 0.9, 1e-3, chi));
  EXPECT_NEAR(crit.indicator(), 0.1, 1e-15);
  EXPECT_TRUE(crit.update(sigma2, kNoInnovation, chi * 0.95, 1e-3, chi)) << "5 % is above threshold_off";
  EXPECT_FALSE(crit.update(sigma2, kNoInnovation, chi * 0.995, 1e-3, chi));
  EXPECT_FALSE(crit.update(sigma2, kNoInnovation, chi * 0.95, 1e-3, chi)) << "5 % is below threshold_on";
  EXPECT_TRUE(crit.update(sigma2, kNoInnovation, chi * 1.2, 1e-3, chi)) << "on again above threshold_on";
  EXPECT_THROW(crit.update(sigma2, kNoInnovation, chi, 1e-3), std::invalid_argument) << "no truth given";
}

TEST(ActivationCriterion, NamesRoundTripAndBadInputIsRejected)
{
  for (auto m : {Mode::Excitation, Mode::Oracle, Mode::Always})
    EXPECT_EQ(ActivationCriterion::modeFromName(ActivationCriterion::modeName(m)), m);
  EXPECT_THROW(ActivationCriterion::modeFromName("sometimes"), std::invalid_argument);
  EXPECT_THROW(ActivationCriterion(Mode::Excitation, 1.5, 0.01, 500), std::invalid_argument);
  EXPECT_THROW(ActivationCriterion(Mode::Excitation, 0.01, 0.1, 500), std::invalid_argument) << "off above on";
  EXPECT_THROW(ActivationCriterion(Mode::Excitation, 0.1, 0.01, -5), std::invalid_argument);
  ActivationCriterion crit(Mode::Excitation, 0.1, 0.01, 500);
  EXPECT_THROW(crit.update(vpColVector(4, 0.0), vpColVector(6, 0.0), kChiHat, 1e-3), std::invalid_argument);
}
