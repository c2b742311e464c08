#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <visp_active/core/ActiveCost.h>
#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

TEST(ActiveCost, GradientMatchesFiniteDifferencesOfTheValue)
{
  const ActiveCost cost(1, 10, 1, 4);
  for (unsigned int seed = 1; seed < 6; ++seed) {
    Scene scene(4, seed);
    const vpColVector s = scene.s(), g = cost.gradient(s, scene.u);
    const double h = 1e-6;
    for (unsigned int j = 0; j < 6; ++j) {
      vpColVector up = scene.u, um = scene.u;
      up[j] += h;
      um[j] -= h;
      // central difference: O(h^2 V''') ~ 1e-11 truncation, eps |V| / h ~ 1e-9 rounding
      EXPECT_NEAR(g[j], (cost.value(s, up) - cost.value(s, um)) / (2 * h), 1e-7) << "seed " << seed << " j " << j;
    }
  }
}

TEST(ActiveCost, TermIsKTimesGradientOrPureDamping)
{
  const ActiveCost cost(2, 10, 1, 4);
  Scene scene(4, 9);
  const vpColVector s = scene.s();
  const vpColVector on = cost.term(s, scene.u, true), off = cost.term(s, scene.u, false), g = cost.gradient(s, scene.u);
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(on[j], 2 * g[j]);
    EXPECT_DOUBLE_EQ(off[j], -2 * 4 * scene.u[j]);
  }
}

TEST(ActiveCost, RejectsNonPositiveGains)
{
  EXPECT_THROW(ActiveCost(0, 10, 1, 4), std::invalid_argument);
  EXPECT_THROW(ActiveCost(1, 10, -1, 4), std::invalid_argument);
  EXPECT_THROW(ActiveCost(1, 10, 1, 0), std::invalid_argument);
}

TEST(ActiveCost, AscentRatioIsTheClosedFormOfALateralMotion)
{
  // A centred symmetric target and a lateral v: grad_v sigma^2 = 2 v exactly (sum x = sum y = 0),
  // so |P grad V_sigma| / (k_sigma |v|) = 2 gamma / (gamma + sigma^2), sigma^2 = |v|^2, with P = I on v.
  const ActiveCost cost(1, 10, 1, 4);
  vpColVector s(8);
  const double c[4][2] = {{-0.1, -0.1}, {0.1, -0.1}, {0.1, 0.1}, {-0.1, 0.1}};
  for (unsigned int i = 0; i < 4; ++i) {
    s[2 * i] = c[i][0];
    s[2 * i + 1] = c[i][1];
  }
  vpColVector u(6, 0.0);
  u[0] = 0.3;
  u[1] = -0.4;
  vpMatrix P;
  P.eye(6);
  EXPECT_NEAR(cost.ascentRatio(s, u, P), 2 / (1 + 0.25), 1e-12);
  u = 0;
  u[2] = 0.2; // an approach along the optical axis: only the v_z part, 2 mean(x^2 + y^2) v_z
  EXPECT_NEAR(cost.ascentRatio(s, u, P), 2 * 0.02 / (1 + 0.02 * 0.04), 1e-12);
  u[2] = 0.001;
  EXPECT_TRUE(std::isinf(cost.ascentRatio(s, u, P))) << "still starting from rest";
}

TEST(ActiveCost, SeedDirectionIsTheFastestGrowthOfSigmaInTheNullSpace)
{
  // d maximises the growth d^T Q_v d of sigma^2 over unit directions in the range of P.
  const ActiveCost cost(1, 10, 1, 4);
  for (unsigned int seed = 1; seed < 5; ++seed) {
    Scene scene(4, seed);
    const vpColVector s = scene.s();
    vpColVector j(6);
    for (unsigned int k = 0; k < 6; ++k)
      j[k] = std::cos(1.0 + seed + k);
    vpMatrix P;
    P.eye(6);
    P -= (j * j.t()) / j.sumSquare();
    const vpColVector d = cost.seedDirection(s, scene.u, P);
    EXPECT_NEAR(d.frobeniusNorm(), 1, 1e-12);
    EXPECT_NEAR((P * d - d).frobeniusNorm(), 0, 1e-12) << "in the null space";
    auto growth = [&](const vpColVector &v) {
      vpColVector vv = v, zero(6, 0.0);
      return SfmModel::meanSigmaSquared(s, vv) - SfmModel::meanSigmaSquared(s, zero);
    };
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    for (int trial = 0; trial < 200; ++trial) {
      vpColVector v(6);
      for (unsigned int k = 0; k < 6; ++k)
        v[k] = g(rng);
      v = P * v;
      v /= v.frobeniusNorm();
      EXPECT_LE(growth(v), growth(d) + 1e-12);
    }
    EXPECT_GE(d * scene.u, 0) << "oriented along the current twist";
  }
}

TEST(ActiveCost, SwirlPenaltyIsKTimesTheGradientOfMinusHalfKeTimesTheSwirlRateSquared)
{
  // addSwirlPenalty adds k grad_u of W(u) = -(k_e / 2) |Pi L u|^2 / nu^2, Pi = I - e e^T / nu^2:
  // checked against central differences of W (quadratic in u: the difference is exact up to
  // rounding, eps |W| / h ~ 1e-9).
  const double k = 1.5, kE = 0.005;
  const ActiveCost cost(k, 10, 1, 4, kE);
  for (unsigned int seed = 1; seed < 5; ++seed) {
    Scene scene(4, seed);
    const vpColVector s = scene.s(), chi = scene.chi();
    const vpMatrix L = InteractionMatrix::compute(s, chi);
    vpColVector e = s;
    for (unsigned int r = 0; r < e.size(); ++r)
      e[r] = 0.1 * std::sin(3.0 * r + seed); // any error
    auto W = [&](const vpColVector &u) {
      const vpColVector eDot = L * u;
      const double c = (e * eDot) / e.sumSquare();
      const vpColVector ePerp = eDot - e * c;
      return -0.5 * kE * ePerp.sumSquare() / e.sumSquare();
    };
    vpColVector r(6, 0.0);
    cost.addSwirlPenalty(e, L * scene.u, L, r);
    const double h = 1e-6;
    for (unsigned int j = 0; j < 6; ++j) {
      vpColVector up = scene.u, um = scene.u;
      up[j] += h;
      um[j] -= h;
      EXPECT_NEAR(r[j], k * (W(up) - W(um)) / (2 * h), 1e-7) << "seed " << seed << " j " << j;
    }
  }
  vpColVector r(6, 1.0);
  ActiveCost(1, 10, 1, 4).addSwirlPenalty(vpColVector(8, 0.1), vpColVector(8, 0.2), vpMatrix(8, 6, 1.0), r);
  EXPECT_EQ(r.sum(), 6.0) << "k_e = 0: nothing added";
  EXPECT_THROW(ActiveCost(1, 10, 1, 4, -1), std::invalid_argument);
}
