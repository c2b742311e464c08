#include <visp_active/FreeCamera.h>

#include <cmath>
#include <stdexcept>

#include <visp3/core/vpExponentialMap.h>
#include <visp3/robot/vpRobot.h>

namespace visp_active
{
FreeCamera::FreeCamera(const vpHomogeneousMatrix &cMo0, double maxTranslationSpeed, double maxRotationSpeed)
  : m_cMo(cMo0), m_maxTranslation(maxTranslationSpeed), m_maxRotation(maxRotationSpeed)
{
  if (!cMo0.isAnHomogeneousMatrix())
    throw std::invalid_argument("FreeCamera: the initial pose is not a valid homogeneous transformation");
  if (!(maxTranslationSpeed >= 0) || !(maxRotationSpeed >= 0) || !std::isfinite(maxTranslationSpeed) ||
      !std::isfinite(maxRotationSpeed))
    throw std::invalid_argument("FreeCamera: the speed limits must be >= 0 (0: no limit)");
}

void FreeCamera::setVelocity(const vpColVector &v)
{
  checkTwist(v, "FreeCamera::setVelocity");
  if (stopped())
    return;
  if (m_maxTranslation <= 0 && m_maxRotation <= 0) {
    m_velocity = v;
    return;
  }
  vpColVector vMax(6, INFINITY);
  for (unsigned int i = 0; i < 3; ++i) {
    if (m_maxTranslation > 0)
      vMax[i] = m_maxTranslation;
    if (m_maxRotation > 0)
      vMax[i + 3] = m_maxRotation;
  }
  m_velocity = vpRobot::saturateVelocities(v, vMax);
}

void FreeCamera::move(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("FreeCamera::move: dt must be positive, got " + std::to_string(dt));
  m_cMo = vpExponentialMap::direct(m_velocity, dt).inverse() * m_cMo;
}
} // namespace visp_active
