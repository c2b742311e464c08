#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <vector>

#include <visp_active/core/Observer.h>
#include <visp_active/core/SfmModel.h>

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
  Euler steps dt, the camera moved exactly and measured by exact projection at every step.
*/
double maxGapToClosedForm(double dt, double alpha)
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
    const double z = scene.chi(t)[0] - obs.chiHat()[0];
    gap = std::max(gap, std::abs(z - z0 * (1 + w * t) * std::exp(-w * t)));
    obs.computeDerivatives(scene.s(t), scene.u);
    obs.integrate(dt);
  }
  return gap / std::abs(z0);
}

/*!
  The same constant excitation measured every frame of T = m dt, predicted between frames, each
  frame corrected by Observer::correct over its interval: the error before each correction,
  z_k / z0 of point 0 for the first \p frames frames, with kappa = sqrt(alpha) sigma T.
*/
std::vector<double> errorAtFrames(double kappa, unsigned int frames, unsigned int m = 40)
{
  Scene scene(4, 7);
  scene.u = vpColVector(6, 0.0);
  scene.u[0] = 0.12;
  scene.u[1] = -0.05;
  const double alpha = 500, sigma = std::hypot(scene.u[0], scene.u[1]);
  const double T = kappa / (std::sqrt(alpha) * sigma), dt = T / m;
  Observer obs(alpha, 1.0);
  vpColVector chiHat0 = scene.chi();
  for (unsigned int i = 0; i < chiHat0.size(); ++i)
    chiHat0[i] *= 0.6;
  obs.initialize(scene.s(), chiHat0);
  const double z0 = scene.chi()[0] - chiHat0[0];
  std::vector<double> z;
  for (unsigned int k = 0; k <= frames * m; ++k) {
    const double t = k * dt;
    if (k % m == 0) {
      z.push_back((scene.chi(t)[0] - obs.chiHat()[0]) / z0);
      obs.correct(scene.s(t), scene.u, T);
    } else {
      obs.predict(scene.u);
    }
    obs.integrate(dt);
  }
  return z;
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

TEST(Observer, CorrectionPerFrameHasTheContinuousDesignsPolesAtAnyRate)
{
  // With the excitation constant the error map over one frame is linear with a double pole p: a
  // Jordan block, so from (xi, z) = (0, z0) the error before the k-th correction is exactly
  // z0 p^k (1 + k (1 - p) / p). The discrete correction puts p at the continuous design's
  // e^{-kappa}. One Euler step of eq. (2) per frame instead has poles of modulus above 1 past
  // kappa = 0.83 (1.6 at kappa = 1): it fails this at every kappa below, and diverges.
  // Tolerance: the scene's projection and the Euler prediction between frames agree to rounding
  // (the motion is linear), so the gap is rounding, 1e-9 of z0 over 12 frames.
  for (double kappa : {0.3, 1.0, 1.5, 2.0}) {
    const std::vector<double> z = errorAtFrames(kappa, 12);
    const double p = std::exp(-kappa);
    for (unsigned int k = 0; k < z.size(); ++k)
      EXPECT_NEAR(z[k], std::pow(p, k) * (1 + k * (1 - p) / p), 1e-9) << "kappa " << kappa << ", frame " << k;
  }
}

TEST(Observer, PredictionBetweenFramesLeavesTheDepthAlone)
{
  // Without a measurement the model alone runs: f_u = 0 here, so chi_hat does not move between
  // corrections, and xi is 0.
  Scene scene(4, 7);
  scene.u = vpColVector(6, 0.0);
  scene.u[0] = 0.12;
  Observer obs(500, 1);
  obs.initialize(scene.s(), scene.chi() * 0.6);
  obs.correct(scene.s(0.01), scene.u, 0.01);
  obs.integrate(1e-3);
  const vpColVector before = obs.chiHat();
  for (int k = 0; k < 20; ++k) {
    obs.predict(scene.u);
    obs.integrate(1e-3);
    EXPECT_EQ(obs.xi().frobeniusNorm(), 0.0);
  }
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_EQ(obs.chiHat()[i], before[i]);
}

namespace
{
/*!
  Lateral translation at speed V whose direction turns at rho rad/s (v_z = 0, w = 0: f_u = 0, chi
  constant), the features moved by the same explicit Euler step as the observer's prediction, so
  that the error (xi, z) obeys exactly the linear dynamics the predicted error runs. Returns the
  largest gap between predictedError() and |z / z0| over all points and steps; \p actual is the
  fraction of point 0's error left at the end, \p phiPrediction the (1 + Phi) e^{-Phi} of the
  accumulated rate Phi. \p framesEvery: 0 measures at every step, m > 0 every m steps.
*/
double predictedErrorGap(double rho, double &actual, double &phiPrediction, unsigned int framesEvery = 0)
{
  const double alpha = 500, V = 0.2, dt = 1e-3;
  const unsigned int n = 4, steps = 2000;
  vpColVector s(2 * n), chi(n), chiHat(n);
  for (unsigned int i = 0; i < n; ++i) {
    s[2 * i] = 0.1 * (i % 2 ? 1 : -1);
    s[2 * i + 1] = 0.1 * (i / 2 ? 1 : -1);
    chi[i] = 1.5 + 0.2 * i;
    chiHat[i] = 1.0;
  }
  Observer obs(alpha, 1.0);
  obs.initialize(s, chiHat);
  double gap = 0, phi = 0;
  for (unsigned int k = 0; k <= steps; ++k) {
    vpColVector u(6, 0.0);
    u[0] = V * std::cos(rho * k * dt);
    u[1] = V * std::sin(rho * k * dt);
    for (unsigned int i = 0; i < n; ++i)
      gap = std::max(gap, std::abs(obs.predictedError()[i] - std::abs((chi[i] - obs.chiHat()[i]) / (chi[i] - 1.0))));
    if (framesEvery == 0)
      obs.computeDerivatives(s, u);
    else if (k % framesEvery == 0)
      obs.correct(s, u, framesEvery * dt);
    else
      obs.predict(u);
    phi += std::sqrt(alpha) * V * dt;
    for (unsigned int i = 0; i < n; ++i) { // the features' own Euler step: x' = -v_x chi
      s[2 * i] -= dt * u[0] * chi[i];
      s[2 * i + 1] -= dt * u[1] * chi[i];
    }
    obs.integrate(dt);
  }
  actual = std::abs((chi[0] - obs.chiHat()[0]) / (chi[0] - 1.0));
  phiPrediction = (1 + phi) * std::exp(-phi);
  return gap;
}
} // namespace

TEST(Observer, PredictedErrorIsTheErrorLeftWhateverTheExcitationDoes)
{
  // The error dynamics are linear here, so the predicted error is the actual fraction left, to
  // rounding (1e-12 of a fraction of at most 1), whether the excitation's direction is fixed or
  // turns, at every step or at frames. Turning at 30 rad/s, faster than the gains act, it leaves
  // most of the error although sqrt(alpha) sigma t = 8.9: the accumulated rate alone would
  // predict (1 + Phi) e^{-Phi} = 1.4e-3.
  for (unsigned int frames : {0u, 33u}) {
    double actual, phiPrediction;
    EXPECT_LT(predictedErrorGap(0.0, actual, phiPrediction, frames), 1e-12);
    EXPECT_LT(actual, 0.01) << "a fixed direction: the error is gone";
    EXPECT_LT(predictedErrorGap(30.0, actual, phiPrediction, frames), 1e-12);
    EXPECT_GT(actual, 0.3) << "a turning direction: most of it is left";
    EXPECT_LT(phiPrediction, 0.002);
  }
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
  EXPECT_THROW(obs.predict(vpColVector(6)), std::logic_error);
  EXPECT_THROW(obs.initialize(vpColVector(8), vpColVector(3)), std::invalid_argument);
  vpColVector negative(4, 1.0);
  negative[1] = -1;
  EXPECT_THROW(obs.initialize(vpColVector(8), negative), std::invalid_argument);
  obs.initialize(vpColVector(8), vpColVector(4, 1.0));
  EXPECT_THROW(obs.integrate(0), std::invalid_argument);
  EXPECT_THROW(obs.correct(vpColVector(8), vpColVector(6), 0), std::invalid_argument);
  EXPECT_THROW(obs.correct(vpColVector(8), vpColVector(6), NAN), std::invalid_argument);
  EXPECT_THROW(obs.gain(4), std::out_of_range);
}

TEST(Observer, RateSpreadsTheCorrectionOverItsInterval)
{
  // correct() applies a frame's innovation at once; chiHatDot() is that jump over the interval on
  // top of f_u: the rate the control laws differentiate. For a short interval the correction is
  // the Euler step of eq. (2): its rate is alpha Omega xi, computeDerivatives()'s, to first order
  // in kappa (here 2e-4: 1e-3 of it).
  Scene scene(4, 3);
  Observer measured(500, 1), corrected(500, 1);
  vpColVector chiHat0 = scene.chi() * 0.7;
  vpColVector sHat0 = scene.s();
  for (unsigned int r = 0; r < sHat0.size(); ++r)
    sHat0[r] += 0.002 * (r % 3 ? 1.0 : -1.0); // a nonzero innovation xi
  measured.initialize(sHat0, chiHat0);
  corrected.initialize(sHat0, chiHat0);
  const double T = 1e-5;
  measured.computeDerivatives(scene.s(), scene.u);
  corrected.correct(scene.s(), scene.u, T);
  for (unsigned int i = 0; i < 4; ++i) {
    const double innovation = measured.chiHatDot()[i] - measured.chiHatModelDot()[i];
    ASSERT_GT(std::abs(innovation), 1e-3) << "the test needs an innovation";
    const double jump = corrected.chiHat()[i] - chiHat0[i];
    // the jump read back from chi_hat carries the rounding of chi_hat itself, a few ulps of it over T
    EXPECT_NEAR(corrected.chiHatDot()[i] - corrected.chiHatModelDot()[i], jump / T, 4 * DBL_EPSILON * chiHat0[i] / T);
    EXPECT_NEAR(jump / T, innovation, 1e-3 * std::abs(innovation)) << "point " << i;
  }
}
