/*!
  \file GeometricSensor.h
  \brief The sensor of geometric mode: the scenario's points projected exactly.
*/
#pragma once

#include <string>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <visp_active/core/FeatureSensor.h>
#include <visp_active/simulation/Scenario.h>

namespace visp_active
{
/*! Exact projection (geometric mode), at every control step or at a camera rate. */
class GeometricSensor : public FeatureSensor
{
public:
  /*! \param scenario the one whose points it projects (Scenario::project), \param rate frames per
      second (0: every control step). */
  explicit GeometricSensor(const Scenario &scenario, double rate = 0) : FeatureSensor(rate), m_scenario(scenario)
  {
  }
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  /*! 0: the features are exact. */
  double errorFloor(const vpHomogeneousMatrix &cdMo) const override
  {
    (void)cdMo;
    return 0;
  }
  std::string mode() const override { return "geometric"; }

private:
  Scenario m_scenario;
  vpColVector m_chi;
};

} // namespace visp_active
