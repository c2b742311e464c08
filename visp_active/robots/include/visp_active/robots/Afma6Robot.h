/*!
  \file Afma6Robot.h
  \brief ViSP's Afma6 gantry with the camera eye-in-hand, integrated in the loop's own time step.
*/
#pragma once

#include <visp3/robot/vpAfma6.h>

#include <visp_active/robots/ArmRobot.h>

namespace visp_active
{
/*!
  \class Afma6Robot
  \brief The Afma6 of ViSP's model (vpAfma6: a gantry of three prismatic joints x, y, z (m) and
  three revolute ones (rad), its joint limits, the eMc of its default tool, the CCMOP gripper's
  camera) carrying the camera, the target fixed at fMo in its base frame (ArmRobot).

  Its joint speeds are bounded as vpRobotAfma6 bounds them: the prismatic joints by their own
  limit (m/s, RobotSettings::maxPrismaticSpeed), the revolute ones by the joint speed limit
  (rad/s); the velocity is scaled uniformly when one exceeds its limit. Its singularity is
  vpSimulatorAfma6's: joint 5 within 0.1 rad of 90 deg (the axes of joints 4 and 6 aligned); the
  controller moves away within 0.15 rad of it.
*/
class Afma6Robot : public ArmRobot
{
public:
  /*!
    \param q0 initial joints (x, y, z in m, then rad; within the limits), \param fMo the target's
    pose in the base frame, \param maxPrismaticSpeed the speed limit of the prismatic joints (m/s,
    > 0), \param maxJointSpeed that of the revolute ones (rad/s, > 0), \param maxTranslationSpeed
    and \param maxRotationSpeed the per-axis bounds of the camera twist (m/s, rad/s; 0: none).
  */
  Afma6Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxPrismaticSpeed, double maxJointSpeed,
             double maxTranslationSpeed = 0, double maxRotationSpeed = 0);

  /*! The configuration near which inverse kinematics picks its solution (docs/robots.md). */
  static vpColVector homeJoints();
  /*! Forward kinematics: the camera pose fMc in the base frame at joints q. */
  static vpHomogeneousMatrix cameraPoseAt(const vpColVector &q);
  /*! Where the target sits by default in the base frame (robot.target unset): 0.5 m in front of
      the camera at homeJoints(), facing it, so that the default desired pose is reached there
      (docs/robots.md). */
  static vpHomogeneousMatrix defaultTarget();
  /*! Joint positions that put the camera at cMo from a target at fMo, the inverse-kinematics
      solution nearest to \p guess; throws std::invalid_argument when the pose is out of reach. */
  static vpColVector solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                 const vpColVector &guess);

  std::string name() const override { return "afma6"; }
  /*! The speed limit of the prismatic joints (m/s). */
  double maxPrismaticSpeed() const { return jointSpeedLimits()[0]; }
  /*! The speed limit of the revolute joints (rad/s). */
  double maxJointSpeed() const { return jointSpeedLimits()[3]; }

protected:
  bool prismatic(unsigned int j) const override { return j < 3; }
  void jacobian(const vpColVector &q, vpMatrix &eJe) const override;
  vpHomogeneousMatrix cameraPose(const vpColVector &q) const override;
  unsigned int singularities(const vpColVector &q, Singularity *out) const override;

private:
  vpAfma6 m_model;
};
} // namespace visp_active
