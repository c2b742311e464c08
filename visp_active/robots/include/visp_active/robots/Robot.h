/*!
  \file Robot.h
  \brief The plant of the loop: takes a camera twist, gives a camera pose.
*/
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <stdexcept>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <visp_active/core/MotionLimits.h>

namespace visp_active
{
/*! Which robot carries the camera (TOML key robot.kind). */
enum class RobotKind {
  FreeCamera, //!< "free_camera": a camera moved by its twist (FreeCamera)
  Viper850,   //!< "viper850": ViSP's Viper 850 arm with the camera eye-in-hand (Viper850Robot)
  Afma6       //!< "afma6": ViSP's Afma6 gantry with the camera eye-in-hand (Afma6Robot)
};

/*! "free_camera", "viper850" or "afma6". */
std::string robotKindName(RobotKind kind);
/*! Inverse of robotKindName; throws std::invalid_argument listing the valid names. */
RobotKind robotKindFromName(const std::string &name);

/*! The robot cannot take the camera to the pose asked (out of reach, or only at a singularity). */
class UnreachablePose : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/*! Settings of the robot (TOML section [robot]). */
struct RobotSettings {
  RobotKind kind = RobotKind::FreeCamera; //!< robot.kind
  /*! robot.max_translation_speed: the largest |v_i| of the camera twist (m/s), as vpRobot applies
      it (vpRobot::saturateVelocities: the twist scaled whole); on the arms on top of their joint
      speeds, as vpSimulatorViper850 does. 0: none (ViSP's vpRobot classes run with 0.2). */
  double maxTranslationSpeed = 0;
  double maxRotationSpeed = 0;    //!< robot.max_rotation_speed: the same for |w_i| (rad/s); 0: none (ViSP's: 0.7)
  /*! robot.target: the target's pose in the arm's base frame, as given; unset (the default, [] in
      TOML): the arm's own, Viper850Robot::defaultTarget() or Afma6Robot::defaultTarget()
      (targetPose()). */
  std::optional<vpHomogeneousMatrix> target;
  /*! robot.joints_deg (in degrees there): the Viper's initial joint positions (rad). Empty: solved from poses.initial
      by inverse kinematics, the solution nearest to the arm's homeJoints(). The Afma6 takes none
      (its prismatic joints have no degrees): its initial joints are solved from poses.initial. */
  vpColVector joints;
  /*! robot.max_joint_speed_deg (in deg/s there): the arm's revolute joint speed limit (rad/s),
      vpRobot's default, as vpSimulatorViper850's. */
  double maxJointSpeed = 0.7;
  /*! robot.max_prismatic_speed: the Afma6's prismatic joint speed limit (m/s), vpRobot's default
      translation speed, by which vpRobotAfma6 bounds them. */
  double maxPrismaticSpeed = 0.2;
  /*! The target's pose in the base frame of the arm that robot.kind names: robot.target, or the
      arm's own (the identity for the free camera, which has no base). */
  vpHomogeneousMatrix targetPose() const;
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
};

/*!
  \class Robot
  \brief A robot carrying the camera, seen from the control loop: it takes a twist command and
  gives the camera pose. Like vpRobot: setVelocity() sends the command (camera frame), the robot
  applies its limits, velocity() is the twist it actually executes, and move(dt) advances it.

  A robot that reaches one of its limits stops, and status() says why ("joint_limit",
  "singularity"); it is "ok" otherwise.
*/
class Robot
{
public:
  virtual ~Robot() = default;

  /*! "free_camera", "viper850". */
  virtual std::string name() const = 0;
  /*! Camera pose with respect to the target frame (cMo): what a sensor measures from. */
  virtual const vpHomogeneousMatrix &cMo() const = 0;
  /*! Commands the camera twist (v, w) in the camera frame for the coming period (6 finite entries). */
  virtual void setVelocity(const vpColVector &v) = 0;
  /*! The twist the robot executes after its limits (camera frame, 6). */
  const vpColVector &velocity() const { return m_velocity; }
  /*! Moves for dt seconds with velocity(); nothing once stopped. */
  virtual void move(double dt) = 0;
  /*! Joint positions (rad); empty for a robot without joints. */
  virtual vpColVector jointPositions() const { return vpColVector(); }
  /*! Distance of each joint to its nearest limit (rad); empty for a robot without joints. */
  virtual vpColVector jointMargins() const { return vpColVector(); }
  /*! The robot's limits at its present configuration, in the camera twist, for the controller
      (ActiveServo::setMotionLimits); false, \p out untouched, for a robot without any. */
  virtual bool motionLimits(MotionLimits &out) const
  {
    (void)out;
    return false;
  }

  /*! "ok", "joint_limit" or "singularity". */
  const std::string &status() const { return m_status; }
  /*! What stopped the robot, naming the joint; empty while "ok". */
  const std::string &message() const { return m_message; }
  /*! True once the robot has stopped at one of its limits (status() is not "ok"): for good. */
  bool stopped() const { return m_status != "ok"; }

  /*! The per-axis bounds of the camera twist (m/s, rad/s; 0: none): RobotSettings::maxTranslationSpeed. */
  double maxTranslationSpeed() const { return m_maxTranslation; }
  /*! The same for the rotation (RobotSettings::maxRotationSpeed). */
  double maxRotationSpeed() const { return m_maxRotation; }

protected:
  /*! Sets the per-axis bounds of the camera twist (>= 0 and finite; 0: none); throws
      std::invalid_argument naming the key otherwise. */
  void setAxisBounds(double maxTranslationSpeed, double maxRotationSpeed);
  /*! \p v within the per-axis bounds as vpRobot::saturateVelocities scales it, or \p v itself,
      into \p out (6). */
  void saturateAxes(const vpColVector &v, vpColVector &out) const;
  /*! Appends the per-axis bounds to \p out's rates, one row per bounded component. */
  void appendAxisRates(MotionLimits &out) const;
  /*! Stops the robot: velocity() becomes 0 and status() the reason. */
  void stop(const std::string &status, const std::string &message);
  /*! Throws std::invalid_argument unless v holds 6 finite numbers. */
  static void checkTwist(const vpColVector &v, const char *where);

  /*! The twist velocity() returns (camera frame, 6): setVelocity() of the derived class sets it
      after its limits, stop() zeroes it. */
  vpColVector m_velocity = vpColVector(6, 0.0);

private:
  std::string m_status = "ok", m_message;
  double m_maxTranslation = 0, m_maxRotation = 0;
};

/*! The robot of \p settings with the camera at pose cMo0 from the target (poses.initial); throws
    UnreachablePose when the robot cannot take the camera there, std::invalid_argument naming the
    key for settings out of range. */
std::shared_ptr<Robot> makeRobot(const RobotSettings &settings, const vpHomogeneousMatrix &cMo0);
} // namespace visp_active
