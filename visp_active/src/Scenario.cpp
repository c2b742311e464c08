#include <visp_active/Scenario.h>
#include <visp_active/SecondOrderIbvs.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpMath.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

namespace visp_active
{
Scenario::Scenario() : points(squareCorners(0.10)), displacementTime(std::numeric_limits<double>::quiet_NaN())
{
  cdMo = poseFromDegrees(0, 0, 0.5, 0, 0, 0);
  cMo = poseFromDegrees(0.05, -0.03, 0.65, 10, -15, 30);
}

vpHomogeneousMatrix Scenario::poseFromDegrees(double tx, double ty, double tz, double rx, double ry, double rz)
{
  return vpHomogeneousMatrix(tx, ty, tz, vpMath::rad(rx), vpMath::rad(ry), vpMath::rad(rz));
}

vpMatrix Scenario::squareCorners(double size)
{
  const double h = 0.5 * size;
  const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  vpMatrix P(4, 3, 0.0);
  for (unsigned int k = 0; k < 4; ++k) {
    P[k][0] = corners[k][0];
    P[k][1] = corners[k][1];
  }
  return P;
}

vpColVector Scenario::poseToDegrees(const vpHomogeneousMatrix &M)
{
  vpColVector p = vpColVector(vpPoseVector(M));
  for (unsigned int i = 3; i < 6; ++i)
    p[i] = vpMath::deg(p[i]);
  return p;
}

vpHomogeneousMatrix Scenario::seenFrom(const vpHomogeneousMatrix &M, double t) const
{
  if (!displacedAt(t))
    return M;
  return M * vpHomogeneousMatrix(displacement[0], displacement[1], displacement[2], 0, 0, 0);
}

int Scenario::project(const vpHomogeneousMatrix &M, vpColVector &s, vpColVector &chi) const
{
  const unsigned int n = pointCount();
  s.resize(2 * n, false);
  chi.resize(n, false);
  for (unsigned int i = 0; i < n; ++i) {
    const double *p = points[i];
    double c[3];
    for (unsigned int r = 0; r < 3; ++r)
      c[r] = M[r][0] * p[0] + M[r][1] * p[1] + M[r][2] * p[2] + M[r][3];
    if (!(c[2] > 0))
      return static_cast<int>(i);
    chi[i] = 1 / c[2];
    s[2 * i] = c[0] * chi[i];
    s[2 * i + 1] = c[1] * chi[i];
  }
  return -1;
}

void Scenario::validate() const
{
  if (points.getCols() != 3)
    throw std::invalid_argument("target.points: expected N rows of (X, Y, Z), got " + std::to_string(points.getCols()) +
                                " columns");
  if (pointCount() < 3)
    throw std::invalid_argument("target.points: at least 3 points are needed to constrain the 6 DOF, got " +
                                std::to_string(pointCount()));
  for (unsigned int i = 0; i < points.getRows(); ++i)
    for (unsigned int j = 0; j < 3; ++j)
      if (!std::isfinite(points[i][j]))
        throw std::invalid_argument("target.points: point " + std::to_string(i) + " has a non-finite coordinate");
  if (displacement.size() != 3)
    throw std::invalid_argument("target.displacement: expected [dx, dy, dz] (m), got " +
                                std::to_string(displacement.size()) + " values");
  for (unsigned int j = 0; j < 3; ++j)
    if (!std::isfinite(displacement[j]))
      throw std::invalid_argument("target.displacement: not finite");
  if (!std::isnan(displacementTime) && !(displacementTime >= 0 && std::isfinite(displacementTime)))
    throw std::invalid_argument("target.displacement_time must be a time >= 0 (s), got " +
                                std::to_string(displacementTime));
  ServoSettings::validate();
  robot.validate();
  requirePositive(duration, "simulation.duration");
  requirePositive(stopTolerance, "simulation.stop_tolerance");
  requirePositive(stopSpeed, "simulation.stop_speed");
  requirePositive(stopHold, "simulation.stop_hold");
  if (duration < dt)
    throw std::invalid_argument("simulation.duration must be at least simulation.dt");
  vpColVector s, chi;
  const std::pair<const vpHomogeneousMatrix *, const char *> poses[] = {{&cMo, "poses.initial"},
                                                                        {&cdMo, "poses.desired"}};
  for (const auto &[pose, key] : poses) {
    if (!pose->isAnHomogeneousMatrix())
      throw std::invalid_argument(std::string(key) + ": not a valid homogeneous transformation");
    const int behind = project(*pose, s, chi);
    if (behind >= 0) {
      std::ostringstream msg;
      msg << key << ": point " << behind << " is behind the camera (Z <= 0)";
      throw std::invalid_argument(msg.str());
    }
  }
  if (robot.kind != RobotKind::FreeCamera)
    makeRobot(robot, cMo); // the initial pose must be reachable: throws naming the key
}
} // namespace visp_active
