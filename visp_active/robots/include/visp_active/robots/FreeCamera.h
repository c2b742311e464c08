/*!
  \file FreeCamera.h
  \brief A free-flying camera: the robot of the paper's simulations.
*/
#pragma once

#include <visp_active/robots/Robot.h>

namespace visp_active
{
/*!
  \class FreeCamera
  \brief A camera moved by its twist u = (v, w) (camera frame): over dt,
  \f$ {}^c\mathbf{M}_o \leftarrow \exp(\mathbf{u}\,dt)^{-1}\,{}^c\mathbf{M}_o \f$, what vpSimulatorCamera
  does, written on cMo so that the fixed integration scheme is explicit. The exponential is
  vpExponentialMap::direct's, in closed form on cMo's entries (no heap allocation; the test holds
  them to 1e-14).

  No saturation unless configured: with maxTranslationSpeed or maxRotationSpeed positive the
  command is scaled as vpRobot::saturateVelocities does, keeping its direction.
*/
class FreeCamera : public Robot
{
public:
  /*! \param cMo0 initial pose; \param maxTranslationSpeed largest |v_i| (m/s), 0 for none;
      \param maxRotationSpeed largest |w_i| (rad/s), 0 for none. */
  explicit FreeCamera(const vpHomogeneousMatrix &cMo0, double maxTranslationSpeed = 0, double maxRotationSpeed = 0);

  std::string name() const override { return "free_camera"; }
  const vpHomogeneousMatrix &cMo() const override { return m_cMo; }
  void setVelocity(const vpColVector &v) override;
  void move(double dt) override;
  /*! Its speed limits as rates of the twist (one row per bounded component); false without any. */
  bool motionLimits(MotionLimits &out) const override;

private:
  vpHomogeneousMatrix m_cMo;
};
} // namespace visp_active
