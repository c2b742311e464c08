#include <visp_active/NormTask.h>
#include <visp_active/SecondOrderIbvs.h>

#include <sstream>
#include <stdexcept>

namespace visp_active
{
NormTask::NormTask(double kp, double kv) : m_kp(kp), m_kv(kv)
{
  requirePositive(kp, "NormTask: kp");
  requirePositive(kv, "NormTask: kv");
}

void NormTask::update(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u)
{
  checkTaskSizes(e, L, Ldot, u, "NormTask::update");
  requireUsable(e, "NormTask::update: e");
  requireUsable(L, "NormTask::update: L");
  requireUsable(Ldot, "NormTask::update: Ldot");
  requireUsable(u, "NormTask::update: u");
  m_nu = e.frobeniusNorm();
  if (!(m_nu > 0)) {
    std::ostringstream msg;
    msg << "NormTask::update: nu = " << m_nu
        << ": the norm task (4) is singular at e = 0; switch to the classical law (3) before";
    throw std::domain_error(msg.str());
  }
  const vpRowVector eT = e.t();
  m_eDot = L * u;
  m_J = (eT * L) / m_nu;
  m_nuDot = m_J * u;
  m_Jdot = (m_eDot.t() * L + eT * Ldot - m_J * m_nuDot) / m_nu;
  const double J2 = m_J.sumSquare();
  if (!(J2 > 0))
    throw std::domain_error("NormTask::update: J_nu = e^T L / nu is zero: e lies in the left null space of L");
  m_Jpinv = m_J.t() / J2;
  m_main = m_Jpinv * (-m_kv * m_nuDot - m_kp * m_nu - m_Jdot * u); // eq. (4), main task
}

vpMatrix NormTask::projector() const
{
  vpMatrix P;
  P.eye(6);
  return P - m_Jpinv * m_J;
}

vpColVector NormTask::project(const vpColVector &r) const
{
  if (r.size() != 6)
    throw std::invalid_argument("NormTask::project: r must have 6 entries, got " + std::to_string(r.size()));
  return r - m_Jpinv * (m_J * r);
}

vpColVector NormTask::acceleration(const vpColVector &r) const { return m_main + project(r); } // eq. (4)
} // namespace visp_active
