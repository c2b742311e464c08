#include <gtest/gtest.h>

#include <visp_active/InteractionMatrix.h>
#include <visp_active/SecondOrderIbvs.h>
#include <visp_active/SfmModel.h>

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

TEST(SecondOrderIbvs, RejectsBadGainsAndSizes)
{
  EXPECT_THROW(SecondOrderIbvs(-1, 4), std::invalid_argument);
  EXPECT_THROW(SecondOrderIbvs(4, 0), std::invalid_argument);
  const SecondOrderIbvs law(4, 4);
  EXPECT_THROW(law.acceleration(vpColVector(8), vpMatrix(6, 6), vpMatrix(8, 6), vpColVector(6)),
               std::invalid_argument);
}
