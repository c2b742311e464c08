#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/core/ActivationCriterion.h>
#include <visp_active/core/Observer.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
using Mode = ActivationCriterion::Mode;
const vpColVector kNoInnovation(8, 0.0), kChiHat(4, 2.0);
} // namespace

namespace
{
/*! The closed-form case of the observer: constant lateral excitation, chi constant. */
struct ConstantExcitation {
  Scene scene{4, 7};
  double alpha = 500;
  ConstantExcitation()
  {
    scene.u = vpColVector(6, 0.0);
    scene.u[0] = 0.12;
    scene.u[1] = -0.05;
  }
  double rate() const { return std::sqrt(alpha) * std::hypot(scene.u[0], scene.u[1]); }
};
} // namespace

TEST(ActivationCriterion, ExcitationTurnsOffWhenTheCriticallyDampedResidualFallsBelowTheThreshold)
{
  // Constant sigma: the observer's predicted error is (1 + w t) e^{-w t}, so the term turns off when
  // (1 + w t) e^{-w t} = threshold_off. Tolerance: the Euler error of the predicted error over
  // the run, O(w dt) = 1e-3 relative, on a time of 0.66 s: 2 ms.
  ConstantExcitation c;
  const double dt = 1e-4, w = c.rate();
  Observer obs(c.alpha, 1.0);
  obs.initialize(c.scene.s(), c.scene.chi() * 0.6);
  ActivationCriterion crit(Mode::Excitation, 0.1, 0.01, c.alpha);
  double tOff = -1;
  for (int k = 0; k < 100000 && tOff < 0; ++k) {
    obs.computeDerivatives(c.scene.s(k * dt), c.scene.u);
    if (!crit.update(obs.predictedError(), kNoInnovation, kChiHat))
      tOff = k * dt;
    obs.integrate(dt);
  }
  double tExpected = 0; // bisection of (1 + w t) e^{-w t} = 0.01
  for (double lo = 0, hi = 10; hi - lo > 1e-12; tExpected = (lo + hi) / 2)
    ((1 + w * (lo + hi) / 2) * std::exp(-w * (lo + hi) / 2) > 0.01 ? lo : hi) = (lo + hi) / 2;
  EXPECT_NEAR(tOff, tExpected, 2e-3);
  EXPECT_FALSE(crit.update(obs.predictedError(), kNoInnovation, kChiHat)) << "no innovation: the estimate stays good";
}

TEST(ActivationCriterion, IndicatorAndErrorEstimateFollowTheObserversActualError)
{
  // The actual relative error of point i is z_i(t) / z_i(0) = (1 + w t) e^{-w t}, which the
  // indicator predicts; the innovation xi_i settles along Omega_i at z_i / sqrt(alpha), so the
  // error estimate sqrt(alpha) |xi_i| / chi_hat_i approaches the actual |z_i| / chi_hat_i (its
  // ratio is Phi / (1 + Phi) from xi(0) = 0). Tolerances: the O(dt) Euler error of the observer
  // against the exact projection, 2 % here.
  ConstantExcitation c;
  const double dt = 1e-4;
  const vpColVector chi = c.scene.chi();
  Observer obs(c.alpha, 1.0);
  obs.initialize(c.scene.s(), chi * 0.6);
  ActivationCriterion crit(Mode::Excitation, 0.99, 0.01, c.alpha);
  double worstPrediction = 0, worstEstimate = 0;
  for (int k = 0; k * dt < 1.0; ++k) {
    const double t = k * dt;
    obs.computeDerivatives(c.scene.s(t), c.scene.u);
    crit.update(obs.predictedError(), obs.xi(), obs.chiHat());
    double actual = 0, estimate = 0;
    for (unsigned int i = 0; i < 4; ++i) {
      actual = std::max(actual, std::abs(chi[i] - obs.chiHat()[i]) / std::abs(chi[i] * 0.4));
      estimate = std::max(estimate, std::abs(chi[i] - obs.chiHat()[i]) / obs.chiHat()[i]);
    }
    worstPrediction = std::max(worstPrediction, std::abs(crit.indicator() - actual));
    const double phi = c.rate() * t;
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
  EXPECT_TRUE(crit.update(vpColVector(4, 0.5), kNoInnovation, kChiHat));
  EXPECT_FALSE(crit.update(vpColVector(4, 0.005), kNoInnovation, kChiHat)) << "0.5 % left: off";
  vpColVector xi(8, 0.0);
  xi[2] = 0.05 * 2.0 / std::sqrt(alpha); // an estimated 5 % error: below threshold_on
  EXPECT_FALSE(crit.update(vpColVector(4, 0.005), xi, kChiHat)) << "hysteresis: 5 % is between off and on";
  EXPECT_FALSE(crit.restarted());
  xi[2] = 0.2 * 2.0 / std::sqrt(alpha); // 20 %
  EXPECT_TRUE(crit.update(vpColVector(4, 0.005), xi, kChiHat));
  EXPECT_NEAR(crit.errorEstimate(), 0.2, 1e-12);
  EXPECT_TRUE(crit.restarted()) << "the caller restarts the predicted error";
  EXPECT_EQ(crit.indicator(), 1.0);
  EXPECT_EQ(crit.reactivations(), 1u);
  EXPECT_TRUE(crit.update(vpColVector(4, 0.9), kNoInnovation, kChiHat));
  EXPECT_FALSE(crit.restarted());
}

TEST(ActivationCriterion, OracleHasHysteresis)
{
  ActivationCriterion crit(Mode::Oracle, 0.1, 0.01, 500);
  const vpColVector chi(4, 2.0), predicted(4, 1.0);
  EXPECT_TRUE(crit.update(predicted, kNoInnovation, chi * 0.9, chi));
  EXPECT_NEAR(crit.indicator(), 0.1, 1e-15);
  EXPECT_TRUE(crit.update(predicted, kNoInnovation, chi * 0.95, chi)) << "5 % is above threshold_off";
  EXPECT_FALSE(crit.update(predicted, kNoInnovation, chi * 0.995, chi));
  EXPECT_FALSE(crit.update(predicted, kNoInnovation, chi * 0.95, chi)) << "5 % is below threshold_on";
  EXPECT_TRUE(crit.update(predicted, kNoInnovation, chi * 1.2, chi)) << "on again above threshold_on";
  EXPECT_THROW(crit.update(predicted, kNoInnovation, chi), std::invalid_argument) << "no truth given";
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
  EXPECT_THROW(crit.update(vpColVector(4, 0.0), vpColVector(6, 0.0), kChiHat), std::invalid_argument);
}
