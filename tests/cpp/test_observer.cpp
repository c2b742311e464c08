#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/Observer.h>
#include <visp_active/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
/*!
  Constant excitation: translation parallel to the image plane (v_z = 0, w = 0), so Omega_i =
  (-v_x, -v_y) and sigma_i are constant, chi is constant and f_u vanishes: the error dynamics of
  eq. (2) are exactly z'' + 2 w z' + w^2 z = 0, w = sqrt(alpha) sigma, xi(0) = 0 so z'(0) = 0, whose
  solution is z0 (1 + w t) e^{-w t}. Returns the largest gap to it over [0, T] of point 0 with
  Euler steps dt, the camera moved exactly and measured by exact projection every stepsPerFrame
  steps (predicting s = s_hat between frames, the innovation weighted by stepsPerFrame).
*/
double maxGapToClosedForm(double dt, double alpha, unsigned int stepsPerFrame = 1)
{
  Scene scene(4, 7);
  scene.u = vpColVector(6, 0.0);
  scene.u[0] = 0.12;
  scene.u[1] = -0.05;
  Observer obs(alpha, 1.0);
  const vpColVector chi = scene.chi();
  vpColVector chiHat0 = chi;
  for (unsigned int i = 0; i < chiHat0.size(); ++i)
    chiHat0[i] = 0.6 * chi[i];
  obs.initialize(scene.s(), chiHat0);
  const double sigma = std::hypot(scene.u[0], scene.u[1]);
  const double w = std::sqrt(alpha) * sigma, z0 = chi[0] - chiHat0[0];
  const double T = 8 / w; // z has fallen to 0.3 % of z0
  double gap = 0;
  const unsigned int steps = static_cast<unsigned int>(std::lround(T / dt));
  for (unsigned int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const vpColVector s = scene.s(t);
    const double z = scene.chi(t)[0] - obs.chiHat()[0];
    gap = std::max(gap, std::abs(z - z0 * (1 + w * t) * std::exp(-w * t)));
    if (k % stepsPerFrame == 0)
      obs.computeDerivatives(s, scene.u, stepsPerFrame);
    else
      obs.computeDerivatives(obs.sHat(), scene.u); // prediction: xi = 0
    obs.integrate(dt);
  }
  return gap / std::abs(z0);
}
} // namespace

TEST(Observer, ConvergesLikeTheCriticallyDampedClosedForm)
{
  // Explicit Euler has global error O(dt): the gap must be small and halve when dt halves.
  // A wrong gain (not critically damped) or a wrong innovation leaves a gap that does not vanish with dt.
  const double alpha = 500;
  const double g1 = maxGapToClosedForm(1e-4, alpha), g2 = maxGapToClosedForm(5e-5, alpha);
  EXPECT_LT(g1, 0.01) << "gap at dt = 1e-4 s";
  EXPECT_NEAR(g1 / g2, 2.0, 0.2) << "first-order convergence of the Euler scheme";
}

TEST(Observer, SampledMeasurementsWithWeightedInnovationKeepTheClosedForm)
{
  // Measurements every T = m dt, innovation weighted by m: the gap to the continuous closed form is
  // O(T) and halves with T; without the weight the correction would be m times too weak and the gap
  // would not shrink.
  const double alpha = 500, dt = 1e-4;
  const double g16 = maxGapToClosedForm(dt, alpha, 16), g8 = maxGapToClosedForm(dt, alpha, 8);
  EXPECT_LT(g16, 0.05);
  EXPECT_NEAR(g16 / g8, 2.0, 0.3) << "first order in the frame period";
}

TEST(Observer, GainIsCriticalAlongOmegaAndDAcross)
{
  Scene scene(3, 11);
  const double alpha = 400, d = 2.5;
  Observer obs(alpha, d);
  obs.initialize(scene.s(), scene.chi());
  obs.computeDerivatives(scene.s(), scene.u);
  const vpMatrix O = SfmModel::omega(scene.s(), scene.u);
  for (unsigned int i = 0; i < 3; ++i) {
    const double ox = O[i][2 * i], oy = O[i][2 * i + 1], sigma = std::hypot(ox, oy);
    const vpMatrix H = obs.gain(i);
    vpColVector n(2), m(2);
    n[0] = ox / sigma;
    n[1] = oy / sigma;
    m[0] = -n[1];
    m[1] = n[0];
    const vpColVector Hn = H * n, Hm = H * m;
    for (unsigned int r = 0; r < 2; ++r) {
      EXPECT_NEAR(Hn[r], 2 * std::sqrt(alpha) * sigma * n[r], 1e-12); // rounding of a 2x2 product
      EXPECT_NEAR(Hm[r], d * m[r], 1e-12);
    }
    EXPECT_NEAR(obs.sigmaSquared()[i], sigma * sigma, 1e-14);
  }
}

TEST(Observer, GainIsDIdentityWithoutExcitation)
{
  Scene scene(4, 3);
  Observer obs(500, 1.5);
  obs.initialize(scene.s(), scene.chi());
  obs.computeDerivatives(scene.s(), vpColVector(6, 0.0));
  const vpMatrix H = obs.gain(2);
  EXPECT_EQ(H[0][0], 1.5);
  EXPECT_EQ(H[1][1], 1.5);
  EXPECT_EQ(H[0][1], 0.0);
}

TEST(Observer, ModelPartIsFuOfTheEstimate)
{
  Scene scene(4, 5);
  Observer obs(500, 1);
  vpColVector chiHat = scene.chi() * 0.7;
  obs.initialize(scene.s(), chiHat);
  obs.computeDerivatives(scene.s(), scene.u);
  const vpColVector fu = SfmModel::fu(scene.s(), chiHat, scene.u);
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_DOUBLE_EQ(obs.chiHatModelDot()[i], fu[i]);
}

TEST(Observer, RejectsBadInput)
{
  EXPECT_THROW(Observer(-1, 1), std::invalid_argument);
  EXPECT_THROW(Observer(500, 0), std::invalid_argument);
  Observer obs(500, 1);
  EXPECT_THROW(obs.computeDerivatives(vpColVector(8), vpColVector(6)), std::logic_error);
  EXPECT_THROW(obs.initialize(vpColVector(8), vpColVector(3)), std::invalid_argument);
  vpColVector negative(4, 1.0);
  negative[1] = -1;
  EXPECT_THROW(obs.initialize(vpColVector(8), negative), std::invalid_argument);
  obs.initialize(vpColVector(8), vpColVector(4, 1.0));
  EXPECT_THROW(obs.integrate(0), std::invalid_argument);
  EXPECT_THROW(obs.gain(4), std::out_of_range);
}

TEST(Observer, RateCountsTheInnovationOnceWhateverItsWeight)
{
  // A measurement covering w steps applies w times the innovation at once (the catch-up of the
  // interval); chiHatRate() keeps it at weight 1, the rate the control laws differentiate.
  Scene scene(4, 3);
  Observer once(500, 1), caughtUp(500, 1);
  vpColVector chiHat0 = scene.chi();
  for (unsigned int i = 0; i < chiHat0.size(); ++i)
    chiHat0[i] *= 0.7;
  vpColVector sHat0 = scene.s();
  for (unsigned int r = 0; r < sHat0.size(); ++r)
    sHat0[r] += 0.002 * (r % 3 ? 1.0 : -1.0); // a nonzero innovation xi
  once.initialize(sHat0, chiHat0);
  caughtUp.initialize(sHat0, chiHat0);
  const double w = 17;
  once.computeDerivatives(scene.s(), scene.u);
  caughtUp.computeDerivatives(scene.s(), scene.u, w);
  for (unsigned int i = 0; i < 4; ++i) {
    const double model = caughtUp.chiHatModelDot()[i], innovation = once.chiHatDot()[i] - model;
    ASSERT_GT(std::abs(innovation), 1e-3) << "the test needs an innovation";
    EXPECT_DOUBLE_EQ(caughtUp.chiHatRate()[i], once.chiHatDot()[i]) << "point " << i;
    EXPECT_DOUBLE_EQ(once.chiHatRate()[i], once.chiHatDot()[i]) << "point " << i;
    // the same sum in another order: rounding of the larger of the terms
    EXPECT_NEAR(caughtUp.chiHatDot()[i], model + w * innovation, 1e-14 * (std::abs(model) + w * std::abs(innovation)))
        << "point " << i;
  }
}
