#include <visp_active/AlignmentTask.h>
#include <visp_active/SecondOrderIbvs.h>

#include <stdexcept>

namespace visp_active
{
AlignmentTask::AlignmentTask(double kAlign) : m_kAlign(kAlign) { requirePositive(kAlign, "AlignmentTask: kAlign"); }

vpColVector AlignmentTask::perpendicularError(const vpColVector &e, const vpColVector &eDot)
{
  if (e.size() != eDot.size())
    throw std::invalid_argument("AlignmentTask::perpendicularError: e and eDot differ in size");
  const double nu2 = e.sumSquare();
  if (!(nu2 > 0))
    throw std::domain_error("AlignmentTask::perpendicularError: e = 0, its direction is undefined");
  return eDot - e * ((e.t() * eDot) / nu2);
}

vpColVector AlignmentTask::acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L,
                                        const vpMatrix &Ldot, const vpColVector &u) const
{
  checkTaskSizes(e, L, Ldot, u, "AlignmentTask::acceleration");
  requireUsable(L, "AlignmentTask::acceleration: L");
  requireUsable(Ldot, "AlignmentTask::acceleration: Ldot");
  requireUsable(u, "AlignmentTask::acceleration: u");
  if (task.eDot().size() != e.size())
    throw std::invalid_argument("AlignmentTask::acceleration: the norm task was not updated at this e");
  guardLinearAlgebra();
  const vpColVector &eDot = task.eDot();
  const double nu = task.nu(), nu2 = nu * nu;
  const double eTeDot = e.t() * eDot;
  const vpColVector ePerp = eDot - e * (eTeDot / nu2);
  // Pi' e' with Pi = I - e e^T / nu^2
  const vpColVector PiDotEDot =
      -(eDot * (eTeDot / nu2) + e * (eDot.sumSquare() / nu2)) + e * (2 * eTeDot * eTeDot / (nu2 * nu2));
  const vpColVector &a = task.mainAcceleration();
  const vpColVector eAcc = L * a + Ldot * u; // e'' without the secondary term
  const vpColVector PiEAcc = eAcc - e * ((e.t() * eAcc) / nu2);
  const vpMatrix LP = L - (L * task.jacobianPseudoInverse()) * task.jacobian();
  return a + LP.pseudoInverse() * (-m_kAlign * ePerp - PiDotEDot - PiEAcc);
}
} // namespace visp_active
