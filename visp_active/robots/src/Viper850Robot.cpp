#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/core/Checks.h>
#include <visp_active/robots/Viper850Robot.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpMath.h>

namespace visp_active
{
namespace
{
/*! vpViper850 with its Denavit-Hartenberg lengths readable (they are protected in vpViper). */
struct Viper850Geometry : vpViper850 {
  double shoulder(const vpColVector &q) const // distance of the wrist centre to the axis of joint 1
  {
    return a2 * std::cos(q[1]) - a3 * std::cos(q[1] + q[2]) + std::sin(q[1] + q[2]) * d4 + a1;
  }
  // its derivatives in q2 and q3
  double shoulderDq2(const vpColVector &q) const
  {
    return -a2 * std::sin(q[1]) + a3 * std::sin(q[1] + q[2]) + std::cos(q[1] + q[2]) * d4;
  }
  double shoulderDq3(const vpColVector &q) const
  {
    return a3 * std::sin(q[1] + q[2]) + std::cos(q[1] + q[2]) * d4;
  }
  double elbow(const vpColVector &q) const { return a3 * std::sin(q[2]) + std::cos(q[2]) * d4; }
  double elbowDq3(const vpColVector &q) const { return a3 * std::cos(q[2]) - std::sin(q[2]) * d4; }
};
// the bands of the singularities' margins: |sin q5| and metres
constexpr double kWristBand = 0.15, kLengthBand = 0.1;

// vpSimulatorViper850's distances to the singularities (singularityTest): |sin q5|, and metres for the others
constexpr double kSingularityDistance = 0.1;

std::string jointName(unsigned int j) { return "joint " + std::to_string(j + 1); }

void checkJoints(const vpColVector &q, const vpViper850 &model)
{
  if (q.size() != 6)
    throw std::invalid_argument("the Viper 850 has 6 joints, got " + std::to_string(q.size()) + " positions");
  const vpColVector qMin = model.getJointMin(), qMax = model.getJointMax();
  for (unsigned int j = 0; j < 6; ++j)
    if (!(q[j] >= qMin[j] && q[j] <= qMax[j])) {
      std::ostringstream msg;
      msg << jointName(j) << " at " << vpMath::deg(q[j]) << " deg is outside its limits [" << vpMath::deg(qMin[j])
          << ", " << vpMath::deg(qMax[j]) << "] deg";
      throw std::invalid_argument(msg.str());
    }
}
} // namespace

Viper850Robot::Viper850Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxJointSpeed)
  : m_fMo(fMo), m_q(q0), m_qDot(6, 0.0), m_maxJointSpeed(maxJointSpeed)
{
  checkJoints(q0, m_model);
  requirePositive(maxJointSpeed, "Viper850Robot: maxJointSpeed");
  if (!fMo.isAnHomogeneousMatrix())
    throw std::invalid_argument("Viper850Robot: fMo is not a valid homogeneous transformation");
  vpHomogeneousMatrix eMc;
  m_model.get_eMc(eMc);
  m_eVc.buildFrom(eMc);
  m_cVe.buildFrom(eMc.inverse());
  const std::string singular = nearSingularity(q0);
  if (!singular.empty())
    throw std::invalid_argument("the initial configuration is at the " + singular);
  updatePose();
}

vpColVector Viper850Robot::homeJoints()
{
  vpColVector q(6, 0.0);
  q[1] = vpMath::rad(-105);
  q[2] = vpMath::rad(220);
  q[4] = vpMath::rad(30);
  return q;
}

vpHomogeneousMatrix Viper850Robot::cameraPoseAt(const vpColVector &q)
{
  static const vpViper850 model;
  if (q.size() != 6)
    throw std::invalid_argument("the Viper 850 has 6 joints, got " + std::to_string(q.size()) + " positions");
  return model.get_fMc(q);
}

vpColVector Viper850Robot::solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                       const vpColVector &guess)
{
  const vpViper850 model;
  vpColVector q = guess;
  if (model.getInverseKinematics(fMo * cMo.inverse(), q) == 0)
    throw std::invalid_argument("the Viper 850 cannot reach this camera pose within its joint limits");
  return q;
}

void Viper850Robot::updatePose() { m_cMo = m_model.get_fMc(m_q).inverse() * m_fMo; }

std::string Viper850Robot::nearSingularity(const vpColVector &q) const
{
  static const Viper850Geometry geometry;
  if (std::abs(std::sin(q[4])) < kSingularityDistance)
    return "wrist singularity (joint 5 near 0 deg)";
  if (std::abs(geometry.elbow(q)) < kSingularityDistance)
    return "elbow singularity (joint 3, arm stretched)";
  if (std::abs(geometry.shoulder(q)) < kSingularityDistance)
    return "shoulder singularity (wrist centre on the axis of joint 1)";
  return "";
}

void Viper850Robot::setVelocity(const vpColVector &v)
{
  checkTwist(v, "Viper850Robot::setVelocity");
  if (stopped())
    return;
  vpMatrix eJe;
  m_model.get_eJe(m_q, eJe);
  m_qDot = eJe.inverseByLU() * (m_eVc * v);
  double scale = 1;
  for (unsigned int j = 0; j < 6; ++j)
    if (std::abs(m_qDot[j]) * scale > m_maxJointSpeed)
      scale = m_maxJointSpeed / std::abs(m_qDot[j]);
  m_qDot *= scale;
  m_velocity = m_cVe * (eJe * m_qDot);
}

void Viper850Robot::move(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("Viper850Robot::move: dt must be positive, got " + formatNumber(dt));
  if (stopped())
    return;
  const vpColVector qMin = m_model.getJointMin(), qMax = m_model.getJointMax();
  m_q += dt * m_qDot;
  updatePose();
  for (unsigned int j = 0; j < 6; ++j) {
    if (m_q[j] >= qMin[j] && m_q[j] <= qMax[j])
      continue;
    const bool upper = m_q[j] > qMax[j];
    m_q[j] = upper ? qMax[j] : qMin[j]; // held at the limit
    updatePose();
    std::ostringstream msg;
    msg << jointName(j) << " reached its " << (upper ? "upper" : "lower") << " limit (" << vpMath::deg(m_q[j])
        << " deg)";
    stop("joint_limit", msg.str());
    m_qDot = 0;
    return;
  }
  const std::string singular = nearSingularity(m_q);
  if (!singular.empty()) {
    stop("singularity", "reached the " + singular);
    m_qDot = 0;
  }
}

bool Viper850Robot::motionLimits(MotionLimits &out) const
{
  static const Viper850Geometry geometry;
  vpMatrix eJe;
  m_model.get_eJe(m_q, eJe);
  const vpMatrix A = eJe.inverseByLU() * vpMatrix(m_eVc); // q' = A u
  out.rates = A;
  out.rateBound.resize(6, false);
  out.rateBound = m_maxJointSpeed;
  out.marginRates.resize(9, 6, false);
  out.margins.resize(9, false);
  out.bands.resize(9, false);
  const vpColVector qMin = m_model.getJointMin(), qMax = m_model.getJointMax();
  auto margin = [&](unsigned int k, double m, double band, const double *gradient) { // gradient: d m / d q
    out.margins[k] = m;
    out.bands[k] = band;
    for (unsigned int c = 0; c < 6; ++c) {
      double g = 0;
      for (unsigned int j = 0; j < 6; ++j)
        g += gradient[j] * A[j][c];
      out.marginRates[k][c] = g;
    }
  };
  for (unsigned int j = 0; j < 6; ++j) {
    double gradient[6] = {0, 0, 0, 0, 0, 0};
    const bool upper = qMax[j] - m_q[j] < m_q[j] - qMin[j];
    gradient[j] = upper ? -1 : 1;
    margin(j, upper ? qMax[j] - m_q[j] : m_q[j] - qMin[j], kJointBand * (qMax[j] - qMin[j]), gradient);
  }
  {
    const double s5 = std::sin(m_q[4]);
    double gradient[6] = {0, 0, 0, 0, (s5 >= 0 ? 1 : -1) * std::cos(m_q[4]), 0};
    margin(6, std::abs(s5) - kSingularityDistance, kWristBand, gradient);
  }
  {
    const double f = geometry.elbow(m_q), sign = f >= 0 ? 1 : -1;
    double gradient[6] = {0, 0, sign * geometry.elbowDq3(m_q), 0, 0, 0};
    margin(7, std::abs(f) - kSingularityDistance, kLengthBand, gradient);
  }
  {
    const double f = geometry.shoulder(m_q), sign = f >= 0 ? 1 : -1;
    double gradient[6] = {0, sign * geometry.shoulderDq2(m_q), sign * geometry.shoulderDq3(m_q), 0, 0, 0};
    margin(8, std::abs(f) - kSingularityDistance, kLengthBand, gradient);
  }
  return true;
}

vpColVector Viper850Robot::jointMargins() const
{
  const vpColVector qMin = m_model.getJointMin(), qMax = m_model.getJointMax();
  vpColVector margin(6);
  for (unsigned int j = 0; j < 6; ++j)
    margin[j] = std::min(m_q[j] - qMin[j], qMax[j] - m_q[j]);
  return margin;
}
} // namespace visp_active
