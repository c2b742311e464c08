#include <visp_active/internal/Checks.h>
#include <visp_active/core/OrbitExcitation.h>

#include "SmallLinearAlgebra.h"

#include <Eigen/QR>

#include <cmath>
#include <stdexcept>

namespace visp_active
{
namespace
{
constexpr double kPi = 3.14159265358979323846;
// The current direction is kept while it reaches this share of the best candidate's speed: the
// candidates tie on a free camera, and a direction that jumps between them is the swirl itself.
constexpr double kKeepShare = 0.9;
} // namespace

OrbitExcitation::OrbitExcitation(double turnRate) : m_turnRate(turnRate)
{
  requirePositive(turnRate, "OrbitExcitation: turnRate (active.turn_rate)");
}

void OrbitExcitation::reset() { m_chosen = false; }

void OrbitExcitation::orbitAt(double theta, vpColVector &q) const
{
  const double c = std::cos(theta), s = std::sin(theta);
  for (unsigned int k = 0; k < 6; ++k)
    q[k] = c * m_Q0[k] + s * m_Q1[k];
}

double OrbitExcitation::reachAt(double theta, const TwistProjection &bounds, const vpColVector &from, double speed)
{
  orbitAt(theta, m_candidate);
  return lateralSpeed(m_candidate, bounds, from, speed);
}

double OrbitExcitation::lateralSpeed(const vpColVector &q, const TwistProjection &bounds, const vpColVector &from,
                                     double speed) const
{
  const double lateral = std::hypot(q[0], q[1]);
  if (!(lateral > 0))
    return 0;
  return lateral * bounds.largestStep(from.data, q.data, speed / lateral);
}

void OrbitExcitation::update(const vpMatrix &L, const vpMatrix &main, const TwistProjection &bounds,
                             const vpColVector &from, double speed, double h)
{
  const unsigned int k = main.getRows();
  if (L.getCols() != 6 || k >= 6 || (k > 0 && main.getCols() != 6) || from.size() != 6)
    throw std::invalid_argument("OrbitExcitation::update: L must be 2N x 6, the main task at most 5 rows of 6 and "
                                "the twist 6");
  requireUsable(L, "OrbitExcitation::update: L");
  requireUsable(main, "OrbitExcitation::update: the main task");
  requireFinite(from.data, 6, "OrbitExcitation::update: the twist");
  requireNonNegative(speed, "OrbitExcitation::update: speed");
  requireNonNegative(h, "OrbitExcitation::update: h");
  // Z: an orthonormal basis of the null space of M, the last 6 - k columns of the Q of M^T's QR
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 5> Mt(6, k);
  for (unsigned int r = 0; r < k; ++r)
    for (unsigned int c = 0; c < 6; ++c)
      Mt(c, r) = main[r][c];
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 5>> qr(Mt);
  if (k > 0 && qr.rank() < static_cast<Eigen::Index>(k))
    throw std::domain_error("OrbitExcitation: the main task's rows are dependent");
  const detail::Matrix6 Q = qr.householderQ();
  const Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> Z = Q.rightCols(6 - k);
  // H = L^T L + eps I + w S^T S, S the lateral rows; the orbit y solves (Z^T H Z) y = w Z^T S^T phi
  detail::Matrix6 H;
  detail::Vector6 unused;
  detail::normalEquations(L, [](unsigned int) { return 0.0; }, H, unused);
  H += kRegularisation * detail::Matrix6::Identity();
  H(0, 0) += kLateralWeight;
  H(1, 1) += kLateralWeight;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>; // on the stack
  const Small ZHZ = Z.transpose() * H * Z;
  const Eigen::LLT<Small> llt(ZHZ);
  if (llt.info() != Eigen::Success)
    throw std::domain_error("OrbitExcitation: no orbit: the system of the orbit is singular");
  for (unsigned int axis = 0; axis < 2; ++axis) {
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> rhs = kLateralWeight * Z.row(axis).transpose();
    const detail::Vector6 q = Z * llt.solve(rhs);
    vpColVector &out = axis == 0 ? m_Q0 : m_Q1;
    for (unsigned int i = 0; i < 6; ++i)
      out[i] = q[i];
  }
  // the best direction of the candidates, the current one kept while it does nearly as well
  double best = -1, bestTheta = m_theta;
  for (unsigned int c = 0; c < kCandidates; ++c) {
    const double theta = 2 * kPi * c / kCandidates, value = reachAt(theta, bounds, from, speed);
    if (value > best * (1 + 1e-9)) {
      best = value;
      bestTheta = theta;
    }
  }
  if (!m_chosen) {
    m_theta = bestTheta;
    m_chosen = true;
  } else if (reachAt(m_theta, bounds, from, speed) < kKeepShare * best) { // turn, at most turnRate h
    const double gap = std::remainder(bestTheta - m_theta, 2 * kPi), step = m_turnRate * h;
    m_theta += std::abs(gap) <= step ? gap : std::copysign(step, gap);
  }
  m_theta = std::remainder(m_theta, 2 * kPi);
  orbitAt(m_theta, m_q);
  m_reachable = lateralSpeed(m_q, bounds, from, speed);
}
} // namespace visp_active
