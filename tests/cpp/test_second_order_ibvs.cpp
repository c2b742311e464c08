#include <gtest/gtest.h>

#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
struct LawInputs {
  vpColVector e, u;
  vpMatrix L, Ld;
  LawInputs(unsigned int n, unsigned int seed)
  {
    Scene scene(n, seed);
    Scene goal(n, seed + 100);
    const vpColVector s = scene.s(), chi = scene.chi();
    e = s - goal.s() * 0.1 - s * 0.9; // a modest error
    u = scene.u;
    L = InteractionMatrix::compute(s, chi);
    Ld = InteractionMatrix::derivative(s, chi, L * u, SfmModel::fu(s, chi, u));
  }
};
} // namespace

TEST(SecondOrderIbvs, ThreePointsGiveTheExactSecondOrderErrorDynamics)
{
  // With N = 3, L is 6x6 and invertible: e'' = L u' + L' u must equal -kv e' - kp e exactly.
  const LawInputs st(3, 21);
  const SecondOrderIbvs law(4, 3);
  const vpColVector uDot = law.acceleration(st.e, st.L, st.Ld, st.u);
  const vpColVector eDdot = st.L * uDot + st.Ld * st.u;
  const vpColVector target = -3.0 * (st.L * st.u) - 4.0 * st.e;
  for (unsigned int i = 0; i < 6; ++i)
    EXPECT_NEAR(eDdot[i], target[i], 1e-9); // cond(L) ~ 1e2..1e3 times eps times |e''|
}

TEST(SecondOrderIbvs, FourPointsSolveTheLeastSquaresProblem)
{
  // Normal equations: L^T (L u' + L' u + kv e' + kp e) = 0.
  const LawInputs st(4, 22);
  const SecondOrderIbvs law(4, 4);
  const vpColVector uDot = law.acceleration(st.e, st.L, st.Ld, st.u);
  const vpColVector residual = st.L.t() * (st.L * uDot + st.Ld * st.u + 4.0 * (st.L * st.u) + 4.0 * st.e);
  for (unsigned int i = 0; i < 6; ++i)
    EXPECT_NEAR(residual[i], 0.0, 1e-9);
}

TEST(SecondOrderIbvs, NormalEquationsAgreeWithViSPsPseudoInverse)
{
  // The law solves L^T L u' = L^T b by Cholesky; ViSP's SVD pseudo-inverse is the reference. The
  // normal equations square the condition number: cond(L) ~ 1e2..1e3 here, so they agree to
  // cond^2 eps ~ 1e-10 relative; 1e-9 of |u'|.
  const SecondOrderIbvs law(4, 3);
  for (unsigned int n : {3u, 4u, 6u, 10u})
    for (unsigned int seed = 1; seed <= 5; ++seed) {
      const LawInputs st(n, 40 + 10 * n + seed);
      const vpColVector b = -3.0 * (st.L * st.u) - 4.0 * st.e - st.Ld * st.u;
      const vpColVector expected = st.L.pseudoInverse() * b;
      const vpColVector uDot = law.acceleration(st.e, st.L, st.Ld, st.u);
      vpColVector inPlace(2, 0.0); // resized by the call
      law.acceleration(st.e, st.L, st.Ld, st.u, inPlace);
      for (unsigned int i = 0; i < 6; ++i) {
        EXPECT_NEAR(uDot[i], expected[i], 1e-9 * expected.frobeniusNorm()) << "N = " << n << ", seed " << seed;
        EXPECT_EQ(inPlace[i], uDot[i]) << "the in-place overload is the same computation";
      }
    }
}

TEST(SecondOrderIbvs, RankDeficientLFallsBackOnViSPsSvd)
{
  // Four coincident points: L has rank 2 and its normal matrix is singular, so the Cholesky is
  // refused and the law takes ViSP's least-norm solution, the same computation as the reference
  // here (1e-12 for the SVD's own rounding).
  vpColVector s(8), chi(4, 2.0), u(6);
  for (unsigned int i = 0; i < 4; ++i) {
    s[2 * i] = 0.1;
    s[2 * i + 1] = -0.05;
  }
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = 0.1 * (j + 1);
  vpColVector e(8);
  for (unsigned int r = 0; r < 8; ++r)
    e[r] = 0.01 * (r % 3) - 0.02;
  const vpMatrix L = InteractionMatrix::compute(s, chi);
  const vpMatrix Ld = InteractionMatrix::derivative(s, chi, L * u, SfmModel::fu(s, chi, u));
  const SecondOrderIbvs law(4, 3);
  const vpColVector expected = L.pseudoInverse() * (-3.0 * (L * u) - 4.0 * e - Ld * u);
  const vpColVector uDot = law.acceleration(e, L, Ld, u);
  for (unsigned int i = 0; i < 6; ++i)
    EXPECT_NEAR(uDot[i], expected[i], 1e-12);
}

TEST(SecondOrderIbvs, RejectsBadGainsAndSizes)
{
  EXPECT_THROW(SecondOrderIbvs(-1, 4), std::invalid_argument);
  EXPECT_THROW(SecondOrderIbvs(4, 0), std::invalid_argument);
  const SecondOrderIbvs law(4, 4);
  EXPECT_THROW(law.acceleration(vpColVector(8), vpMatrix(6, 6), vpMatrix(8, 6), vpColVector(6)),
               std::invalid_argument);
}

TEST(SecondOrderIbvs, FreedDirectionsLeaveTheDominantOnesTheLawAndTakeR)
{
  // With the two weakest directions of L freed: the error along the dominant left singular
  // vectors u_i follows e_i'' = -kv e_i' - kp e_i exactly, whatever r; the acceleration along the
  // freed right singular vectors is r's projection; with freed = 0 it is eq. (3) itself.
  const LawInputs st(4, 23);
  const SecondOrderIbvs law(4, 3);
  vpColVector r(6);
  for (unsigned int j = 0; j < 6; ++j)
    r[j] = 0.3 * std::cos(1.0 + j);
  vpColVector uDot, plain;
  law.acceleration(st.e, st.L, st.Ld, st.u, r, 2, uDot);
  vpMatrix U, V;
  vpColVector S;
  U = st.L;
  U.svd(S, V); // U <- left singular vectors, S descending
  const vpColVector eDdot = st.L * uDot + st.Ld * st.u, target = -3.0 * (st.L * st.u) - 4.0 * st.e;
  for (unsigned int i = 0; i < 4; ++i) {
    const vpColVector ui = U.getCol(i);
    EXPECT_NEAR(ui * eDdot, ui * target, 1e-9) << "dominant direction " << i; // cond(L) eps |e''|
  }
  for (unsigned int i = 4; i < 6; ++i) {
    const vpColVector vi = V.getCol(i);
    EXPECT_NEAR(vi * uDot, vi * r, 1e-9) << "freed direction " << i;
  }
  law.acceleration(st.e, st.L, st.Ld, st.u, r, 0, uDot);
  law.acceleration(st.e, st.L, st.Ld, st.u, plain);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(uDot[j], plain[j], 1e-9 * plain.frobeniusNorm());
  EXPECT_THROW(law.acceleration(st.e, st.L, st.Ld, st.u, r, 6, uDot), std::invalid_argument);
}
