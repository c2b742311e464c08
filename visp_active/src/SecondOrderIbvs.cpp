#include <visp_active/SecondOrderIbvs.h>

#include "SmallLinearAlgebra.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
using detail::Matrix6;
using detail::Vector6;

SecondOrderIbvs::SecondOrderIbvs(double kp, double kv) : m_kp(kp), m_kv(kv)
{
  requirePositive(kp, "SecondOrderIbvs: kp");
  requirePositive(kv, "SecondOrderIbvs: kv");
}

vpColVector SecondOrderIbvs::acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                          const vpColVector &u) const
{
  vpColVector out;
  acceleration(e, L, Ldot, u, out);
  return out;
}

void SecondOrderIbvs::acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                   const vpColVector &u, vpColVector &out) const
{
  checkTaskSizes(e, L, Ldot, u, "SecondOrderIbvs::acceleration");
  requireUsable(e, "SecondOrderIbvs::acceleration: e");
  requireUsable(L, "SecondOrderIbvs::acceleration: L");
  requireUsable(Ldot, "SecondOrderIbvs::acceleration: Ldot");
  requireUsable(u, "SecondOrderIbvs::acceleration: u");
  // eq. (3): u' = L^+ b, b = -kv e' - kp e - L' u with e' = L u, one entry per feature
  auto b = [&](unsigned int r) { return -m_kv * detail::dot(L[r], u.data, 6) - m_kp * e[r] - detail::dot(Ldot[r], u.data, 6); };
  // L has full column rank 6 (N >= 3 points in general position): L^+ b solves L^T L x = L^T b
  Matrix6 G;
  Vector6 g;
  detail::normalEquations(L, b, G, g);
  Vector6 x;
  if (detail::solveSymmetric<6>(G, g, x)) {
    detail::assign6(out, x);
    return;
  }
  guardLinearAlgebra(); // L (nearly) rank deficient: ViSP's SVD pseudo-inverse, least norm
  out = L.pseudoInverse() * detail::stackRows(e.size(), b);
}
} // namespace visp_active
