#include <gtest/gtest.h>

#include <visp3/core/vpExponentialMap.h>

#include <visp_active/core/AlignmentTask.h>
#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
/*! e_perp and e at time h of the true motion starting at (cMo, u) with constant acceleration uDot. */
void perpendicularErrorAt(const Scenario &sc, const vpColVector &sStar, const vpColVector &u, const vpColVector &uDot,
                          double h, vpColVector &ePerp, vpColVector &e)
{
  // Midpoint twist: the pose is exact to O(h^3) (Magnus expansion), so central differences stay O(h^2).
  const vpHomogeneousMatrix cMo = vpExponentialMap::direct(u + uDot * (h / 2), h).inverse() * sc.cMo;
  vpColVector s, chi;
  sc.project(cMo, s, chi);
  e = s - sStar;
  ePerp = AlignmentTask::perpendicularError(e, InteractionMatrix::compute(s, chi) * (u + uDot * h));
}
/*! A random scene of n points, a goal 20 % of the way to another scene's features, and the norm
    task (kp = kv = 4) updated there. */
struct AlignmentInputs {
  Scene scene;
  vpColVector sStar, s, chi, e;
  vpMatrix L, Ld;
  NormTask task{4, 4};
  AlignmentInputs(unsigned int n, unsigned int seed, unsigned int goalSeed)
    : scene(n, seed), sStar(Scene(n, goalSeed).s() * 0.2 + scene.s() * 0.8), s(scene.s()), chi(scene.chi())
  {
    L = InteractionMatrix::compute(s, chi);
    Ld = InteractionMatrix::derivative(s, chi, L * scene.u, SfmModel::fu(s, chi, scene.u));
    e = s - sStar;
    task.update(e, L, Ld, scene.u);
  }
};
} // namespace

class AlignmentTaskTest : public ::testing::TestWithParam<unsigned int>
{
};

TEST_P(AlignmentTaskTest, PerpendicularErrorDecaysAtKAlignWhileNuKeepsItsDynamics)
{
  // N = 3: L is invertible, e is in its range and e_perp is fully controllable, so the part of
  // de_perp/dt orthogonal to e must be exactly -k_a e_perp (its part along e is fixed by geometry:
  // e^T e_perp = 0 gives e^T e_perp' = -|e_perp|^2).
  const AlignmentInputs in(3, GetParam(), GetParam() + 70);
  const Scene &scene = in.scene;
  const vpColVector &sStar = in.sStar, &e = in.e;
  const vpMatrix &L = in.L, &Ld = in.Ld;
  const NormTask &task = in.task;
  const double kAlign = 7;
  const vpColVector uDot = AlignmentTask(kAlign).acceleration(task, e, L, Ld, scene.u);

  EXPECT_NEAR(task.jacobian() * uDot, task.jacobian() * task.mainAcceleration(), 1e-9);

  const double h = 1e-5;
  vpColVector ePerpP, ePerpM, eP, eM, ePerp0, e0;
  perpendicularErrorAt(scene.scenario, sStar, scene.u, uDot, h, ePerpP, eP);
  perpendicularErrorAt(scene.scenario, sStar, scene.u, uDot, -h, ePerpM, eM);
  perpendicularErrorAt(scene.scenario, sStar, scene.u, uDot, 0, ePerp0, e0);
  const vpColVector rate = (ePerpP - ePerpM) / (2 * h);
  const vpColVector rateAcross = rate - e0 * ((e0.t() * rate) / e0.sumSquare());
  for (unsigned int i = 0; i < 6; ++i)
    // O(h^2) truncation on O(1) third derivatives, amplified by 1/nu^2 ~ 1e2 through Pi: 1e-6.
    EXPECT_NEAR(rateAcross[i], -kAlign * ePerp0[i], 1e-6) << "component " << i;
}

namespace
{
/*! The law written with the matrices of its definition, Pi = I - e e^T / nu^2 and its derivative
    Pi' = -(e' e^T + e e'^T) / nu^2 + 2 (e^T e') e e^T / nu^4, and ViSP's SVD for (L P)^+. */
vpColVector alignmentBySvd(const NormTask &task, double kAlign, const vpColVector &e, const vpMatrix &L,
                           const vpMatrix &Ld, const vpColVector &u)
{
  const unsigned int m = e.size();
  const vpColVector eDot = L * u;
  const double nu2 = e.sumSquare(), eTeDot = e.t() * eDot;
  vpMatrix I;
  I.eye(m);
  const vpMatrix eeT = e * e.t();
  const vpMatrix Pi = I - eeT / nu2;
  const vpMatrix PiDot = -(eDot * e.t() + e * eDot.t()) / nu2 + eeT * (2 * eTeDot / (nu2 * nu2));
  const vpColVector &a = task.mainAcceleration();
  const vpMatrix LP = L * task.projector();
  return a + LP.pseudoInverse() * (-kAlign * (Pi * eDot) - PiDot * eDot - Pi * (L * a + Ld * u));
}
} // namespace

TEST_P(AlignmentTaskTest, ClosedFormAgreesWithViSPsPseudoInverseOfLP)
{
  // The task solves (L P)^+ on an orthonormal basis of P's range with a 5x5 Cholesky; ViSP's SVD
  // of L P is the reference. They agree to cond(L B)^2 eps, about 1e-10 relative: 1e-9 of |u'|.
  const unsigned int n = 3 + GetParam() % 4;
  const AlignmentInputs in(n, 300 + GetParam(), 400 + GetParam());
  const vpColVector expected = alignmentBySvd(in.task, 7, in.e, in.L, in.Ld, in.scene.u);
  const vpColVector uDot = AlignmentTask(7).acceleration(in.task, in.e, in.L, in.Ld, in.scene.u);
  for (unsigned int i = 0; i < 6; ++i)
    EXPECT_NEAR(uDot[i], expected[i], 1e-9 * expected.frobeniusNorm()) << "N = " << n;
}

INSTANTIATE_TEST_SUITE_P(RandomScenes, AlignmentTaskTest, ::testing::Range(1u, 6u));

TEST(AlignmentTask, RankDeficientLFallsBackOnViSPsSvd)
{
  // Four coincident points: L P has rank 1, the 5x5 normal matrix is singular and the task takes
  // ViSP's least-norm solution, which the reference computes the same way (1e-12: SVD rounding).
  vpColVector s(8), chi(4, 2.0), u(6), e(8);
  for (unsigned int i = 0; i < 4; ++i) {
    s[2 * i] = 0.1;
    s[2 * i + 1] = -0.05;
  }
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = 0.1 * (j + 1);
  for (unsigned int r = 0; r < 8; ++r)
    e[r] = 0.01 * (r % 3) - 0.02;
  const vpMatrix L = InteractionMatrix::compute(s, chi);
  const vpMatrix Ld = InteractionMatrix::derivative(s, chi, L * u, SfmModel::fu(s, chi, u));
  NormTask task(4, 4);
  task.update(e, L, Ld, u);
  const vpColVector expected = alignmentBySvd(task, 7, e, L, Ld, u);
  const vpColVector uDot = AlignmentTask(7).acceleration(task, e, L, Ld, u);
  for (unsigned int i = 0; i < 6; ++i)
    EXPECT_NEAR(uDot[i], expected[i], 1e-12);
}

TEST(AlignmentTask, PerpendicularErrorIsOrthogonalToE)
{
  vpColVector e(4), eDot(4);
  e[0] = 1;
  e[1] = 2;
  eDot[0] = 3;
  eDot[3] = -1;
  const vpColVector p = AlignmentTask::perpendicularError(e, eDot);
  EXPECT_NEAR(e.t() * p, 0.0, 1e-15);
  EXPECT_NEAR(p[3], -1.0, 1e-15);
  EXPECT_THROW(AlignmentTask::perpendicularError(vpColVector(4, 0.0), eDot), std::domain_error);
  EXPECT_THROW(AlignmentTask(-2), std::invalid_argument);
}
