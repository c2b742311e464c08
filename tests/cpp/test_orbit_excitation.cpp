#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/OrbitExcitation.h>
#include <visp_active/simulation/Scenario.h>

using namespace visp_active;

namespace
{
constexpr double kPi = 3.14159265358979323846;

struct View {
  vpColVector s, chi;
  vpMatrix L;
  explicit View(const vpHomogeneousMatrix &cMo)
  {
    const Scenario sc;
    sc.project(cMo, s, chi);
    L = InteractionMatrix::compute(s, chi);
  }
};

// the orbit's objective: |L q|^2 + eps |q|^2 + w |(q_x, q_y) - phi|^2
double objective(const vpMatrix &L, const vpColVector &q, double theta)
{
  const double dx = q[0] - std::cos(theta), dy = q[1] - std::sin(theta);
  return (L * q).sumSquare() + OrbitExcitation::kRegularisation * q.sumSquare() +
         OrbitExcitation::kLateralWeight * (dx * dx + dy * dy);
}
} // namespace

TEST(OrbitExcitation, TheOrbitMovesTheFeaturesLeastForItsLateralVelocity)
{
  // q(theta) minimises |L q|^2 + eps |q|^2 + w |(q_x, q_y) - phi|^2 over the twists of the null
  // space of M: any other such twist costs more. The lateral velocity holds to about |L|^2 / w
  // (1e-3 here, L's entries squared being of order 10).
  const View view(Scenario::poseFromDegrees(0.03, -0.02, 0.65, 10, -15, 30));
  vpMatrix M(1, 6);
  const double row[6] = {0.3, -0.2, 0.1, 0.5, 0.4, -0.6};
  for (unsigned int k = 0; k < 6; ++k)
    M[0][k] = row[k] / std::sqrt(0.3 * 0.3 + 0.2 * 0.2 + 0.01 + 0.25 + 0.16 + 0.36);
  OrbitExcitation orbit(1.0);
  TwistProjection none;
  orbit.update(view.L, M, none, vpColVector(6, 0.0), 0.5, 1e-3);
  const vpColVector &q = orbit.twist();
  EXPECT_NEAR((M * q)[0], 0, 1e-12) << "in the main task's null space";
  EXPECT_NEAR(q[0], std::cos(orbit.angle()), 1e-3);
  EXPECT_NEAR(q[1], std::sin(orbit.angle()), 1e-3);
  // any other twist of the null space of M has a larger objective (the minimum of a convex quadratic)
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  vpMatrix P;
  P.eye(6);
  P -= M.t() * M;
  const double at = objective(view.L, q, orbit.angle());
  for (unsigned int trial = 0; trial < 50; ++trial) {
    vpColVector d(6);
    for (unsigned int k = 0; k < 6; ++k)
      d[k] = 1e-3 * n(rng);
    d = P * d;
    EXPECT_GE(objective(view.L, q + d, orbit.angle()), at * (1 - 1e-12)) << "trial " << trial;
  }
  EXPECT_LT((view.L * q).frobeniusNorm(), 0.1) << "an orbit about the target: the features hardly move";
}

TEST(OrbitExcitation, ItTakesTheDirectionTheBoundsLetGoFastestAndTurnsAtMostItsRate)
{
  const View view(Scenario::poseFromDegrees(0, 0, 0.6, 0, 0, 0));
  OrbitExcitation orbit(2.0);
  TwistProjection bounds;
  // |v_x| <= 0.1 m/s, v_y free up to the speed asked: the best direction is along +-y
  const double vx[6] = {1, 0, 0, 0, 0, 0}, minusVx[6] = {-1, 0, 0, 0, 0, 0};
  bounds.addBound(vx, 0.1);
  bounds.addBound(minusVx, 0.1);
  const vpMatrix none(0, 6);
  orbit.update(view.L, none, bounds, vpColVector(6, 0.0), 0.5, 1e-3);
  EXPECT_NEAR(std::abs(std::sin(orbit.angle())), 1, 1e-9) << "a candidate along y";
  EXPECT_NEAR(orbit.reachableSpeed(), 0.5, 1e-9) << "the speed asked, reachable along y";
  // the bound moves to v_y: the direction turns towards x at most 2 rad/s x 1 ms a period
  TwistProjection other;
  const double vy[6] = {0, 1, 0, 0, 0, 0}, minusVy[6] = {0, -1, 0, 0, 0, 0};
  other.addBound(vy, 0.1);
  other.addBound(minusVy, 0.1);
  double previous = orbit.angle();
  for (unsigned int k = 0; k < 100; ++k) {
    orbit.update(view.L, none, other, vpColVector(6, 0.0), 0.5, 1e-3);
    EXPECT_LE(std::abs(std::remainder(orbit.angle() - previous, 2 * kPi)), 2.0 * 1e-3 + 1e-12) << "period " << k;
    previous = orbit.angle();
  }
  EXPECT_LT(std::abs(std::remainder(orbit.angle(), kPi / 2)), kPi / 2) << "on its way";
  orbit.reset();
  orbit.update(view.L, none, other, vpColVector(6, 0.0), 0.5, 1e-3);
  EXPECT_NEAR(std::abs(std::cos(orbit.angle())), 1, 1e-9) << "after reset(): the best at once";
}

TEST(OrbitExcitation, RefusesWhatItCannotUse)
{
  EXPECT_THROW(OrbitExcitation(0), std::invalid_argument);
  OrbitExcitation orbit(1);
  TwistProjection none;
  const View view(Scenario::poseFromDegrees(0, 0, 0.6, 0, 0, 0));
  vpMatrix dependent(2, 6, 0.0);
  dependent[0][0] = dependent[1][0] = 1;
  EXPECT_THROW(orbit.update(view.L, dependent, none, vpColVector(6, 0.0), 0.5, 1e-3), std::domain_error);
  EXPECT_THROW(orbit.update(view.L, vpMatrix(6, 6), none, vpColVector(6, 0.0), 0.5, 1e-3), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(orbit.update(view.L, vpMatrix(0, 6), none, vpColVector(6, nan), 0.5, 1e-3), std::invalid_argument);
  EXPECT_THROW(orbit.update(view.L, vpMatrix(0, 6), none, vpColVector(6, 0.0), -0.5, 1e-3), std::invalid_argument);
  EXPECT_THROW(orbit.update(view.L, vpMatrix(0, 6), none, vpColVector(6, 0.0), 0.5, nan), std::invalid_argument);
}
