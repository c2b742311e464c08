#include <visp_active/internal/Checks.h>
#include <visp_active/core/FeatureSensor.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace visp_active
{
FeatureSensor::FeatureSensor(double rate) : m_rate(rate)
{
  if (!(rate >= 0) || !std::isfinite(rate))
    throw std::invalid_argument("camera.rate must be positive (or 0: every control step), got " + formatNumber(rate));
}

bool FeatureSensor::frameDue(unsigned int k, double dt) const
{
  if (m_rate <= 0 || k == 0)
    return true;
  return frameDueAt((k - 1) * dt, k * dt);
}

bool FeatureSensor::frameDueAt(double tPrevious, double t) const
{
  if (m_rate <= 0)
    return true;
  // 1e-9: t r lands on an integer in exact arithmetic; keep floating-point rounding from missing it
  return std::floor(t * m_rate + 1e-9) > std::floor(tPrevious * m_rate + 1e-9);
}

double FeatureSensor::errorFloor(const vpHomogeneousMatrix &cdMo) const
{
  (void)cdMo;
  return std::numeric_limits<double>::quiet_NaN();
}

} // namespace visp_active
