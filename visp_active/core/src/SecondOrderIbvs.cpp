#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/internal/Checks.h>

#include "SmallLinearAlgebra.h"

#include <Eigen/Eigenvalues>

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

void SecondOrderIbvs::acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                                   const vpColVector &u, const vpColVector &r, unsigned int freed,
                                   vpColVector &out) const
{
  if (freed > 5)
    throw std::invalid_argument("SecondOrderIbvs::acceleration: at most 5 of the 6 directions can be freed, got " +
                                std::to_string(freed));
  if (r.size() != 6)
    throw std::invalid_argument("SecondOrderIbvs::acceleration: r must have 6 entries, got " + std::to_string(r.size()));
  checkTaskSizes(e, L, Ldot, u, "SecondOrderIbvs::acceleration");
  requireUsable(e, "SecondOrderIbvs::acceleration: e");
  requireUsable(L, "SecondOrderIbvs::acceleration: L");
  requireUsable(Ldot, "SecondOrderIbvs::acceleration: Ldot");
  requireUsable(u, "SecondOrderIbvs::acceleration: u");
  requireUsable(r, "SecondOrderIbvs::acceleration: r");
  auto b = [&](unsigned int row) {
    return -m_kv * detail::dot(L[row], u.data, 6) - m_kp * e[row] - detail::dot(Ldot[row], u.data, 6);
  };
  Matrix6 G;
  Vector6 g;
  detail::normalEquations(L, b, G, g);
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(G); // eigenvalues ascending: the freed ones first
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()[freed] > 0))
    throw std::domain_error("SecondOrderIbvs::acceleration: L has fewer than " + std::to_string(6 - freed) +
                            " independent directions to regulate");
  const auto &V = eig.eigenvectors();
  Vector6 x = Vector6::Zero();
  for (unsigned int i = 0; i < 6; ++i)
    x += V.col(i) * (i < freed ? V.col(i).dot(detail::map6(r)) : V.col(i).dot(g) / eig.eigenvalues()[i]);
  detail::assign6(out, x);
}
} // namespace visp_active

namespace visp_active
{
void SecondOrderIbvs::freedProjector(const vpMatrix &L, unsigned int freed, vpMatrix &P)
{
  vpMatrix dominant;
  freedProjector(L, freed, P, dominant);
}

void SecondOrderIbvs::freedProjector(const vpMatrix &L, unsigned int freed, vpMatrix &P, vpMatrix &dominant)
{
  if (freed > 6 || L.getCols() != 6)
    throw std::invalid_argument("SecondOrderIbvs::freedProjector: L must have 6 columns and freed be at most 6");
  requireUsable(L, "SecondOrderIbvs::freedProjector: L");
  Matrix6 G;
  Vector6 g;
  detail::normalEquations(L, [](unsigned int) { return 0.0; }, G, g);
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(G); // eigenvalues ascending: the freed ones first
  if (eig.info() != Eigen::Success)
    throw std::domain_error("SecondOrderIbvs::freedProjector: no eigen-decomposition of L^T L");
  Matrix6 M = Matrix6::Zero();
  for (unsigned int i = 0; i < freed; ++i)
    M += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose();
  P.resize(6, 6, false);
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      P[i][j] = M(i, j);
  dominant.resize(6 - freed, 6, false);
  for (unsigned int i = freed; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      dominant[i - freed][j] = eig.eigenvectors()(j, i);
}
} // namespace visp_active
