#include <visp_active/simulation/GeometricSensor.h>

namespace visp_active
{
bool GeometricSensor::measure(const vpHomogeneousMatrix &cMo, vpColVector &s)
{
  return m_scenario.project(cMo, s, m_chi) < 0;
}

} // namespace visp_active
