#include <visp_active/internal/Checks.h>
#include <visp_active/robots/ArmRobot.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpMath.h>

namespace visp_active
{
ArmRobot::ArmRobot(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &eMc, const vpColVector &qMin,
                   const vpColVector &qMax, const vpColVector &speedLimits, double maxTranslationSpeed,
                   double maxRotationSpeed)
  : m_fMo(fMo), m_qMin(qMin), m_qMax(qMax), m_speedLimits(speedLimits), m_qDot(6, 0.0)
{
  if (!fMo.isAnHomogeneousMatrix())
    throw std::invalid_argument("the target's pose fMo is not a valid homogeneous transformation");
  if (qMin.size() != 6 || qMax.size() != 6 || speedLimits.size() != 6)
    throw std::invalid_argument("ArmRobot: an arm has 6 joints, with 6 limits and 6 speed limits");
  for (unsigned int j = 0; j < 6; ++j)
    requirePositive(speedLimits[j], "ArmRobot: a joint speed limit");
  setAxisBounds(maxTranslationSpeed, maxRotationSpeed);
  m_eVc.buildFrom(eMc);
  m_cVe.buildFrom(eMc.inverse());
}

std::string ArmRobot::jointName(unsigned int j) { return "joint " + std::to_string(j + 1); }

std::string ArmRobot::jointValue(unsigned int j, double q) const
{
  std::ostringstream text;
  if (prismatic(j))
    text << q << " m";
  else
    text << vpMath::deg(q) << " deg";
  return text.str();
}

void ArmRobot::initialise(const vpColVector &q0)
{
  if (q0.size() != 6)
    throw std::invalid_argument("the arm has 6 joints, got " + std::to_string(q0.size()) + " positions");
  for (unsigned int j = 0; j < 6; ++j)
    if (!(q0[j] >= m_qMin[j] && q0[j] <= m_qMax[j])) {
      throw std::invalid_argument(jointName(j) + " at " + jointValue(j, q0[j]) + " is outside its limits [" +
                                  jointValue(j, m_qMin[j]) + ", " + jointValue(j, m_qMax[j]) + "]");
    }
  const std::string singular = nearSingularity(q0);
  if (!singular.empty())
    throw std::invalid_argument("the initial configuration is at the " + singular);
  m_q = q0;
  updatePose();
}

void ArmRobot::updatePose() { m_cMo = cameraPose(m_q).inverse() * m_fMo; }

std::string ArmRobot::nearSingularity(const vpColVector &q) const
{
  Singularity near[kMaxSingularities];
  const unsigned int count = singularities(q, near);
  for (unsigned int k = 0; k < count; ++k)
    if (near[k].distance < 0)
      return near[k].name;
  return "";
}

void ArmRobot::setVelocity(const vpColVector &v)
{
  checkTwist(v, "ArmRobot::setVelocity");
  if (stopped())
    return;
  vpMatrix eJe;
  jacobian(m_q, eJe);
  saturateAxes(v, m_bounded);
  m_qDot = eJe.inverseByLU() * (m_eVc * m_bounded);
  double scale = 1;
  for (unsigned int j = 0; j < 6; ++j)
    if (std::abs(m_qDot[j]) * scale > m_speedLimits[j])
      scale = m_speedLimits[j] / std::abs(m_qDot[j]);
  m_qDot *= scale;
  m_velocity = m_cVe * (eJe * m_qDot);
}

void ArmRobot::move(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("ArmRobot::move: dt must be positive, got " + formatNumber(dt));
  if (stopped())
    return;
  m_q += dt * m_qDot;
  updatePose();
  for (unsigned int j = 0; j < 6; ++j) {
    if (m_q[j] >= m_qMin[j] && m_q[j] <= m_qMax[j])
      continue;
    const bool upper = m_q[j] > m_qMax[j];
    m_q[j] = upper ? m_qMax[j] : m_qMin[j]; // held at the limit
    updatePose();
    std::ostringstream msg;
    msg << jointName(j) << " reached its " << (upper ? "upper" : "lower") << " limit (" << jointValue(j, m_q[j]) << ")";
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

bool ArmRobot::motionLimits(MotionLimits &out) const
{
  vpMatrix eJe;
  jacobian(m_q, eJe);
  const vpMatrix A = eJe.inverseByLU() * vpMatrix(m_eVc); // q' = A u
  out.rates = A;
  out.rateBound = m_speedLimits;
  appendAxisRates(out);
  Singularity near[kMaxSingularities];
  const unsigned int count = singularities(m_q, near), rows = 6 + count;
  out.marginRates.resize(rows, 6, false);
  out.margins.resize(rows, false);
  out.bands.resize(rows, false);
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
    const bool upper = m_qMax[j] - m_q[j] < m_q[j] - m_qMin[j];
    gradient[j] = upper ? -1 : 1;
    margin(j, upper ? m_qMax[j] - m_q[j] : m_q[j] - m_qMin[j], kJointBand * (m_qMax[j] - m_qMin[j]), gradient);
  }
  for (unsigned int k = 0; k < count; ++k)
    margin(6 + k, near[k].distance, near[k].band, near[k].gradient);
  return true;
}

vpColVector ArmRobot::jointMargins() const
{
  vpColVector margin(6);
  for (unsigned int j = 0; j < 6; ++j)
    margin[j] = std::min(m_q[j] - m_qMin[j], m_qMax[j] - m_q[j]);
  return margin;
}
} // namespace visp_active
