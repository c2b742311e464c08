#include <visp_active/robots/Afma6Robot.h>
#include <visp_active/robots/FreeCamera.h>
#include <visp_active/robots/Robot.h>
#include <visp_active/robots/Viper850Robot.h>

#include <cmath>
#include <stdexcept>

#include <visp3/core/vpMath.h>
#include <visp3/robot/vpRobot.h>

#include <visp_active/internal/Checks.h>

namespace visp_active
{
namespace
{
// robot.max_translation_speed and max_rotation_speed: >= 0 and finite, 0 for none
void checkAxisBounds(double maxTranslationSpeed, double maxRotationSpeed)
{
  requireNonNegative(maxTranslationSpeed, "robot.max_translation_speed (m/s; 0: no limit)");
  requireNonNegative(maxRotationSpeed, "robot.max_rotation_speed (rad/s; 0: no limit)");
}
} // namespace

std::string robotKindName(RobotKind kind)
{
  switch (kind) {
  case RobotKind::FreeCamera:
    return "free_camera";
  case RobotKind::Viper850:
    return "viper850";
  case RobotKind::Afma6:
    return "afma6";
  }
  return "";
}

RobotKind robotKindFromName(const std::string &name)
{
  for (RobotKind k : {RobotKind::FreeCamera, RobotKind::Viper850, RobotKind::Afma6})
    if (robotKindName(k) == name)
      return k;
  throw std::invalid_argument("unknown robot '" + name + "': expected free_camera, viper850 or afma6");
}

vpHomogeneousMatrix RobotSettings::targetPose() const
{
  if (target)
    return *target;
  switch (kind) {
  case RobotKind::Viper850:
    return Viper850Robot::defaultTarget();
  case RobotKind::Afma6:
    return Afma6Robot::defaultTarget();
  case RobotKind::FreeCamera:
    break;
  }
  return vpHomogeneousMatrix();
}

void RobotSettings::validate() const
{
  checkAxisBounds(maxTranslationSpeed, maxRotationSpeed);
  requirePositive(maxJointSpeed, "robot.max_joint_speed_deg");
  requirePositive(maxPrismaticSpeed, "robot.max_prismatic_speed");
  if (target && !target->isAnHomogeneousMatrix())
    throw std::invalid_argument("robot.target: not a valid homogeneous transformation");
  if (kind == RobotKind::Afma6 && joints.size() != 0)
    throw std::invalid_argument("robot.joints_deg: the Afma6's first three joints are prismatic (metres, not "
                                "degrees): give its camera pose, poses.initial, and leave robot.joints_deg empty");
  if (joints.size() != 0 && joints.size() != 6)
    throw std::invalid_argument("robot.joints_deg: expected the 6 joint positions of the Viper 850, got " +
                                std::to_string(joints.size()));
}

void Robot::setAxisBounds(double maxTranslationSpeed, double maxRotationSpeed)
{
  checkAxisBounds(maxTranslationSpeed, maxRotationSpeed);
  m_maxTranslation = maxTranslationSpeed;
  m_maxRotation = maxRotationSpeed;
}

void Robot::saturateAxes(const vpColVector &v, vpColVector &out) const
{
  if (m_maxTranslation <= 0 && m_maxRotation <= 0) {
    out = v;
    return;
  }
  vpColVector vMax(6, INFINITY);
  for (unsigned int i = 0; i < 3; ++i) {
    if (m_maxTranslation > 0)
      vMax[i] = m_maxTranslation;
    if (m_maxRotation > 0)
      vMax[i + 3] = m_maxRotation;
  }
  out = vpRobot::saturateVelocities(v, vMax);
}

void Robot::appendAxisRates(MotionLimits &out) const
{
  const unsigned int rows = (m_maxTranslation > 0 ? 3 : 0) + (m_maxRotation > 0 ? 3 : 0), first = out.rates.getRows();
  if (rows == 0)
    return;
  vpMatrix rates(first + rows, 6, 0.0);
  vpColVector bounds(first + rows);
  std::copy(out.rates.data, out.rates.data + out.rates.size(), rates.data);
  std::copy(out.rateBound.data, out.rateBound.data + first, bounds.data);
  unsigned int r = first;
  for (unsigned int i = 0; i < 6; ++i) {
    const double bound = i < 3 ? m_maxTranslation : m_maxRotation;
    if (bound <= 0)
      continue;
    rates[r][i] = 1;
    bounds[r++] = bound;
  }
  out.rates = rates;
  out.rateBound = bounds;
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
  const double vMax = settings.maxTranslationSpeed, wMax = settings.maxRotationSpeed;
  const vpHomogeneousMatrix fMo = settings.targetPose();
  // an initial pose out of reach, or reached only at a singularity, is an outcome, not an error
  auto solved = [&](auto make) -> std::shared_ptr<Robot> {
    try {
      return make();
    } catch (const std::invalid_argument &err) {
      throw UnreachablePose(std::string("poses.initial: ") + err.what());
    }
  };
  switch (settings.kind) {
  case RobotKind::FreeCamera:
    return std::make_shared<FreeCamera>(cMo0, vMax, wMax);
  case RobotKind::Viper850: {
    const double speed = settings.maxJointSpeed;
    if (settings.joints.size() == 0)
      return solved([&] {
        const vpColVector q0 = Viper850Robot::solveJoints(fMo, cMo0, Viper850Robot::homeJoints());
        return std::make_shared<Viper850Robot>(q0, fMo, speed, vMax, wMax);
      });
    // joints given: the target is where poses.initial puts it from the camera they place
    const vpColVector &q0 = settings.joints;
    try {
      return std::make_shared<Viper850Robot>(q0, Viper850Robot::cameraPoseAt(q0) * cMo0, speed, vMax, wMax);
    } catch (const std::invalid_argument &err) {
      throw std::invalid_argument(std::string("robot.joints_deg: ") + err.what());
    }
  }
  case RobotKind::Afma6:
    return solved([&] {
      const vpColVector q0 = Afma6Robot::solveJoints(fMo, cMo0, Afma6Robot::homeJoints());
      return std::make_shared<Afma6Robot>(q0, fMo, settings.maxPrismaticSpeed, settings.maxJointSpeed, vMax, wMax);
    });
  }
  throw std::invalid_argument("robot.kind: unknown robot");
}
} // namespace visp_active
