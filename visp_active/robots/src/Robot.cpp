#include <visp_active/robots/FreeCamera.h>
#include <visp_active/robots/Robot.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/robots/Viper850Robot.h>

#include <cmath>
#include <stdexcept>

#include <visp3/core/vpMath.h>

namespace visp_active
{
std::string robotKindName(RobotKind kind)
{
  switch (kind) {
  case RobotKind::FreeCamera:
    return "free_camera";
  case RobotKind::Viper850:
    return "viper850";
  }
  return "";
}

RobotKind robotKindFromName(const std::string &name)
{
  for (RobotKind k : {RobotKind::FreeCamera, RobotKind::Viper850})
    if (robotKindName(k) == name)
      return k;
  throw std::invalid_argument("unknown robot '" + name + "': expected free_camera or viper850");
}

RobotSettings::RobotSettings()
{
  // The target 0.80 m in front of the base, 6 cm above it, facing the robot and tilted 34 deg: the
  // default desired pose is then reached near Viper850Robot::homeJoints(), and the poses users try
  // stay at least 20 deg away from the joint limits and the wrist singularity.
  const double tilt = vpMath::rad(34), c = std::cos(tilt), s = std::sin(tilt);
  const double R[3][3] = {{0, -c, s}, {-1, 0, 0}, {0, -s, -c}}; // columns: x_o = -y_f, y_o, z_o
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      fMo[i][j] = R[i][j];
  fMo[0][3] = 0.80;
  fMo[2][3] = 0.06;
}

void RobotSettings::validate() const
{
  if (!(maxTranslationSpeed >= 0) || !std::isfinite(maxTranslationSpeed))
    throw std::invalid_argument("robot.max_translation_speed must be >= 0 (0: no limit)");
  if (!(maxRotationSpeed >= 0) || !std::isfinite(maxRotationSpeed))
    throw std::invalid_argument("robot.max_rotation_speed must be >= 0 (0: no limit)");
  requirePositive(maxJointSpeed, "robot.max_joint_speed_deg");
  if (!fMo.isAnHomogeneousMatrix())
    throw std::invalid_argument("robot.target: not a valid homogeneous transformation");
  if (joints.size() != 0 && joints.size() != 6)
    throw std::invalid_argument("robot.joints_deg: expected the 6 joint positions of the Viper 850, got " +
                                std::to_string(joints.size()));
}

void Robot::stop(const std::string &status, const std::string &message)
{
  m_status = status;
  m_message = message;
  m_velocity = 0;
}

void Robot::checkTwist(const vpColVector &v, const char *where)
{
  if (v.size() != 6)
    throw std::invalid_argument(std::string(where) + ": a twist has 6 entries (v, w), got " + std::to_string(v.size()));
  for (unsigned int i = 0; i < 6; ++i)
    if (!std::isfinite(v[i]))
      throw std::invalid_argument(std::string(where) + ": the twist is not finite");
}

std::shared_ptr<Robot> makeRobot(const RobotSettings &settings, const vpHomogeneousMatrix &cMo0)
{
  settings.validate();
  switch (settings.kind) {
  case RobotKind::FreeCamera:
    return std::make_shared<FreeCamera>(cMo0, settings.maxTranslationSpeed, settings.maxRotationSpeed);
  case RobotKind::Viper850: {
    const double speed = settings.maxJointSpeed;
    if (settings.joints.size() == 0) {
      vpColVector q0;
      try {
        q0 = Viper850Robot::solveJoints(settings.fMo, cMo0, Viper850Robot::homeJoints());
        return std::make_shared<Viper850Robot>(q0, settings.fMo, speed);
      } catch (const std::invalid_argument &err) { // out of reach, or reached only at a singularity
        throw UnreachablePose(std::string("poses.initial: ") + err.what());
      }
    }
    // joints given: the target is where poses.initial puts it from the camera they place
    const vpColVector &q0 = settings.joints;
    try {
      return std::make_shared<Viper850Robot>(q0, Viper850Robot::cameraPoseAt(q0) * cMo0, speed);
    } catch (const std::invalid_argument &err) {
      throw std::invalid_argument(std::string("robot.joints_deg: ") + err.what());
    }
  }
  }
  throw std::invalid_argument("robot.kind: unknown robot");
}
} // namespace visp_active
