#include <visp_active/SecondOrderIbvs.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
void requirePositive(double value, const char *what)
{
  if (!(value > 0) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << what << " must be a positive finite number, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

void checkTaskSizes(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
                    const char *where)
{
  if (L.getCols() == 6 && L.getRows() == e.size() && Ldot.getCols() == 6 && Ldot.getRows() == e.size() &&
      u.size() == 6)
    return; // the stream below is built only on failure
  std::ostringstream msg;
  if (L.getCols() != 6 || L.getRows() != e.size())
    msg << "L is " << L.getRows() << "x" << L.getCols() << ", expected " << e.size() << "x6";
  else if (Ldot.getCols() != 6 || Ldot.getRows() != e.size())
    msg << "Ldot is " << Ldot.getRows() << "x" << Ldot.getCols() << ", expected " << e.size() << "x6";
  else if (u.size() != 6)
    msg << "u has " << u.size() << " entries, expected 6";
  throw std::invalid_argument(std::string(where) + ": " + msg.str());
}

SecondOrderIbvs::SecondOrderIbvs(double kp, double kv) : m_kp(kp), m_kv(kv)
{
  requirePositive(kp, "SecondOrderIbvs: kp");
  requirePositive(kv, "SecondOrderIbvs: kv");
}

vpColVector SecondOrderIbvs::acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                          const vpColVector &u) const
{
  checkTaskSizes(e, L, Ldot, u, "SecondOrderIbvs::acceleration");
  const vpColVector eDot = L * u;
  return L.pseudoInverse() * (-m_kv * eDot - m_kp * e - Ldot * u); // eq. (3)
}
} // namespace visp_active
