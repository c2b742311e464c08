#include <visp_active/core/AlignmentTask.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/internal/Checks.h>

#include "SmallLinearAlgebra.h"

#include <cmath>
#include <stdexcept>

namespace visp_active
{
using detail::map6;
using detail::Matrix6;
using detail::Vector6;

AlignmentTask::AlignmentTask(double kAlign) : m_kAlign(kAlign) { requirePositive(kAlign, "AlignmentTask: kAlign"); }

namespace
{
// e^T e' / nu^2, the coefficient of e in e_perp = e' - (e^T e' / nu^2) e
double alongError(const vpColVector &e, const vpColVector &eDot, const char *where)
{
  if (e.size() != eDot.size())
    throw std::invalid_argument(std::string(where) + ": e and eDot differ in size");
  const double nu2 = detail::dot(e.data, e.data, e.size());
  if (!(nu2 > 0))
    throw std::domain_error(std::string(where) + ": e = 0, its direction is undefined");
  return detail::dot(e.data, eDot.data, e.size()) / nu2;
}
} // namespace

vpColVector AlignmentTask::perpendicularError(const vpColVector &e, const vpColVector &eDot)
{
  const double c = alongError(e, eDot, "AlignmentTask::perpendicularError");
  vpColVector ePerp(e.size());
  for (unsigned int r = 0; r < e.size(); ++r)
    ePerp[r] = eDot[r] - e[r] * c;
  return ePerp;
}

double AlignmentTask::perpendicularErrorNorm(const vpColVector &e, const vpColVector &eDot)
{
  const double c = alongError(e, eDot, "AlignmentTask::perpendicularErrorNorm");
  double sum = 0;
  for (unsigned int r = 0; r < e.size(); ++r)
    sum += (eDot[r] - e[r] * c) * (eDot[r] - e[r] * c);
  return std::sqrt(sum);
}

vpColVector AlignmentTask::acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L,
                                        const vpMatrix &Ldot, const vpColVector &u) const
{
  vpColVector out;
  acceleration(task, e, L, Ldot, u, out);
  return out;
}

void AlignmentTask::acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                 const vpColVector &u, vpColVector &out) const
{
  solve(task, e, L, Ldot, u, nullptr, out);
}

void AlignmentTask::acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                 const vpColVector &u, const Secondary &secondary, vpColVector &out) const
{
  if (secondary.damped.size() != 6 || !(secondary.lateralWeight >= 0) || !(secondary.dampingWeight > 0))
    throw std::invalid_argument("AlignmentTask::acceleration: the secondary terms need a damped acceleration of 6 "
                                "entries, a lateral weight >= 0 and a damping weight > 0");
  solve(task, e, L, Ldot, u, &secondary, out);
}

void AlignmentTask::solve(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                          const vpColVector &u, const Secondary *secondary, vpColVector &out) const
{
  checkTaskSizes(e, L, Ldot, u, "AlignmentTask::acceleration");
  requireUsable(L, "AlignmentTask::acceleration: L");
  requireUsable(Ldot, "AlignmentTask::acceleration: Ldot");
  requireUsable(u, "AlignmentTask::acceleration: u");
  if (task.eDot().size() != e.size())
    throw std::invalid_argument("AlignmentTask::acceleration: the norm task was not updated at this e");
  const unsigned int m = e.size();
  const vpColVector &eDot = task.eDot();
  const vpColVector &a = task.mainAcceleration();
  const double nu = task.nu(), nu2 = nu * nu;
  const double eTeDot = detail::dot(e.data, eDot.data, m), eDot2 = detail::dot(eDot.data, eDot.data, m);
  // e'' without the secondary term, L a + L' u, and e^T of it
  auto eAcc = [&](unsigned int r) { return detail::dot(L[r], a.data, 6) + detail::dot(Ldot[r], u.data, 6); };
  double eTeAcc = 0;
  for (unsigned int r = 0; r < m; ++r)
    eTeAcc += e[r] * eAcc(r);
  // The target of (LP)^+: -k_a e_perp - Pi' e' - Pi (L a + L' u), with Pi = I - e e^T / nu^2
  auto target = [&](unsigned int r) {
    const double ePerp = eDot[r] - e[r] * (eTeDot / nu2);
    const double PiDotEDot = -(eDot[r] * (eTeDot / nu2) + e[r] * (eDot2 / nu2)) + e[r] * (2 * eTeDot * eTeDot / (nu2 * nu2));
    const double PiEAcc = eAcc(r) - e[r] * (eTeAcc / nu2);
    return -m_kAlign * ePerp - PiDotEDot - PiEAcc;
  };
  Matrix6 G; // L^T L
  Vector6 g; // L^T target
  detail::normalEquations(L, target, G, g);
  // P = I - J^+ J = B B^T with B (6x5) an orthonormal basis of J's null space: the Householder
  // reflection that maps the first axis onto J / |J|, less its first column. Then L P = (L B) B^T
  // and, L B having full column rank 5, (L P)^+ = B (B^T L^T L B)^{-1} B^T L^T.
  const Vector6 j = map6(task.jacobian()).normalized();
  Vector6 w = j;
  w[0] += j[0] >= 0 ? 1 : -1;
  const Matrix6 H = Matrix6::Identity() - (2 / w.squaredNorm()) * w * w.transpose();
  const Eigen::Matrix<double, 6, 5> B = H.rightCols<5>();
  if (secondary) { // + w_o |(n_x, n_y) - a_lat|^2 + w_d |n - a_d|^2 on the null-space acceleration n = B x
    const double wo = secondary->lateralWeight, wd = secondary->dampingWeight;
    for (unsigned int i = 0; i < 2; ++i) {
      G(i, i) += wo;
      g[i] += wo * secondary->lateral[i];
    }
    G += wd * Matrix6::Identity();
    g += wd * map6(secondary->damped);
  }
  Eigen::Matrix<double, 5, 1> x;
  if (detail::solveSymmetric<5>(B.transpose() * G * B, B.transpose() * g, x)) {
    detail::assign6(out, map6(a) + B * x);
    return;
  }
  if (secondary) // regularised by w_d > 0: B^T G B is positive definite unless it is not finite
    throw std::domain_error("AlignmentTask::acceleration: the secondary terms made the system singular");
  guardLinearAlgebra(); // L P (nearly) of rank below 5: ViSP's SVD pseudo-inverse, least norm
  const vpMatrix LP = L - (L * task.jacobianPseudoInverse()) * task.jacobian();
  out = a + LP.pseudoInverse() * detail::stackRows(m, target);
}
} // namespace visp_active
