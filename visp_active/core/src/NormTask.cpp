#include <visp_active/core/NormTask.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/internal/Checks.h>

#include "SmallLinearAlgebra.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
using detail::map6;
using detail::row;
using detail::Vector6;

NormTask::NormTask(double kp, double kv)
  : m_kp(kp), m_kv(kv), m_J(6, 0.0), m_Jdot(6, 0.0), m_Jpinv(6, 0.0), m_main(6, 0.0)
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
  // everything is computed before anything is stored: a refused update leaves the task as it was
  const unsigned int m = e.size();
  const double nu = std::sqrt(detail::dot(e.data, e.data, m));
  if (!(nu > 0)) {
    std::ostringstream msg;
    msg << "NormTask::update: nu = " << nu
        << ": the norm task (4) is singular at e = 0; switch to the classical law (3) before";
    throw std::domain_error(msg.str());
  }
  Vector6 eTL = Vector6::Zero(), dTL = Vector6::Zero();
  for (unsigned int r = 0; r < m; ++r)
    eTL += e[r] * row(L, r).transpose();
  const Vector6 J = eTL / nu;
  const double J2 = J.squaredNorm();
  if (!(J2 > 0))
    throw std::domain_error("NormTask::update: J_nu = e^T L / nu is zero: e lies in the left null space of L");
  // e' = L u and e'^T L + e^T L', one row (feature) at a time
  m_nu = nu;
  m_eDot.resize(m, false);
  for (unsigned int r = 0; r < m; ++r) {
    m_eDot[r] = detail::dot(L[r], u.data, 6);
    dTL += m_eDot[r] * row(L, r).transpose() + e[r] * row(Ldot, r).transpose();
  }
  m_nuDot = J.dot(map6(u));
  const Vector6 Jdot = (dTL - J * m_nuDot) / m_nu;
  Eigen::Map<Vector6>(m_J.data) = J;
  Eigen::Map<Vector6>(m_Jdot.data) = Jdot;
  map6(m_Jpinv) = J / J2;
  map6(m_main) = map6(m_Jpinv) * (-m_kv * m_nuDot - m_kp * m_nu - Jdot.dot(map6(u))); // eq. (4), main task
}

vpMatrix NormTask::projector() const
{
  vpMatrix P;
  projector(P);
  return P;
}

void NormTask::projector(vpMatrix &P) const
{
  P.resize(6, 6, false);
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      P[i][j] = (i == j ? 1.0 : 0.0) - m_Jpinv[i] * m_J[j];
}

vpColVector NormTask::project(const vpColVector &r) const
{
  vpColVector out;
  project(r, out);
  return out;
}

void NormTask::project(const vpColVector &r, vpColVector &out) const
{
  if (r.size() != 6)
    throw std::invalid_argument("NormTask::project: r must have 6 entries, got " + std::to_string(r.size()));
  const Vector6 Pr = map6(r) - map6(m_Jpinv) * map6(m_J).dot(map6(r)); // aliasing-safe: Pr first
  detail::assign6(out, Pr);
}

vpColVector NormTask::acceleration(const vpColVector &r) const
{
  vpColVector out;
  acceleration(r, out);
  return out;
}

void NormTask::acceleration(const vpColVector &r, vpColVector &out) const
{
  project(r, out);
  map6(out) += map6(m_main); // eq. (4)
}
} // namespace visp_active
