#include <visp_active/SecondOrderIbvs.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
SecondOrderIbvs::SecondOrderIbvs(double kp, double kv) : m_kp(kp), m_kv(kv)
{
  requirePositive(kp, "SecondOrderIbvs: kp");
  requirePositive(kv, "SecondOrderIbvs: kv");
}

vpColVector SecondOrderIbvs::acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                          const vpColVector &u) const
{
  checkTaskSizes(e, L, Ldot, u, "SecondOrderIbvs::acceleration");
  requireUsable(e, "SecondOrderIbvs::acceleration: e");
  requireUsable(L, "SecondOrderIbvs::acceleration: L");
  requireUsable(Ldot, "SecondOrderIbvs::acceleration: Ldot");
  requireUsable(u, "SecondOrderIbvs::acceleration: u");
  guardLinearAlgebra();
  const vpColVector eDot = L * u;
  return L.pseudoInverse() * (-m_kv * eDot - m_kp * e - Ldot * u); // eq. (3)
}
} // namespace visp_active
