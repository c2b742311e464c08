/*!
  \file Viper850Robot.h
  \brief ViSP's Viper 850 arm with the camera eye-in-hand, integrated in the loop's own time step.
*/
#pragma once

#include <visp3/robot/vpViper850.h>

#include <visp_active/robots/ArmRobot.h>

namespace visp_active
{
/*!
  \class Viper850Robot
  \brief The Viper 850 of ViSP's model (vpViper850: kinematics, joint limits, eMc of its default
  camera) carrying the camera, the target fixed at fMo in its base frame (ArmRobot: the twist
  bounded per axis, the joint velocities through the robot Jacobian and scaled to the joint speed
  limit, as vpSimulatorViper850 does).

  Its singularities, at vpSimulatorViper850's distances: the wrist (|sin q5| < 0.1), the elbow
  (|a3 sin q3 + d4 cos q3| < 0.1 m: the arm stretched) and the shoulder (the wrist centre within
  0.1 m of the axis of joint 1); the controller moves away within 0.15 (|sin q5|) and 0.1 m of them.
*/
class Viper850Robot : public ArmRobot
{
public:
  /*!
    \param q0 initial joint positions (rad, 6, within the limits), \param fMo the target's pose in
    the base frame, \param maxJointSpeed joint speed limit (rad/s, > 0), \param maxTranslationSpeed
    and \param maxRotationSpeed the per-axis bounds of the camera twist (m/s, rad/s; 0: none).
  */
  Viper850Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxJointSpeed,
                double maxTranslationSpeed = 0, double maxRotationSpeed = 0);

  /*! The configuration near which inverse kinematics picks its solution (rad): (0, -105, 220, 0,
      30, 0) deg, near which the default desired pose is reached, away from the joint limits and
      the wrist singularity. */
  static vpColVector homeJoints();
  /*! Forward kinematics: the camera pose fMc in the base frame at joints q (rad). */
  static vpHomogeneousMatrix cameraPoseAt(const vpColVector &q);
  /*! Where the target sits by default in the base frame (robot.target unset; docs/robots.md says
      why there). */
  static vpHomogeneousMatrix defaultTarget();
  /*! Joint positions that put the camera at cMo from a target at fMo, the inverse-kinematics
      solution nearest to \p guess; throws std::invalid_argument when the pose is out of reach. */
  static vpColVector solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                 const vpColVector &guess);

  std::string name() const override { return "viper850"; }
  /*! The joint speed limit (rad/s) setVelocity() saturates to. */
  double maxJointSpeed() const { return jointSpeedLimits()[0]; }

protected:
  void jacobian(const vpColVector &q, vpMatrix &eJe) const override;
  vpHomogeneousMatrix cameraPose(const vpColVector &q) const override;
  unsigned int singularities(const vpColVector &q, Singularity *out) const override;

private:
  vpViper850 m_model;
};
} // namespace visp_active
