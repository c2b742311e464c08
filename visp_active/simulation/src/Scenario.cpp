#include <visp_active/simulation/Scenario.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/core/SecondOrderIbvs.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>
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

vpColVector Scenario::poseToDegrees(const vpHomogeneousMatrix &M)
{
  vpColVector p = vpColVector(vpPoseVector(M));
  for (unsigned int i = 3; i < 6; ++i)
    p[i] = vpMath::deg(p[i]);
  return p;
}

vpHomogeneousMatrix Scenario::seenFrom(const vpHomogeneousMatrix &M, double t) const
{
  vpHomogeneousMatrix out;
  seenFrom(M, t, out);
  return out;
}

void Scenario::seenFrom(const vpHomogeneousMatrix &M, double t, vpHomogeneousMatrix &out) const
{
  out = M;
  if (!displacedAt(t))
    return;
  for (unsigned int i = 0; i < 3; ++i) // M T(d): the translation becomes t + R d
    out[i][3] += M[i][0] * displacement[0] + M[i][1] * displacement[1] + M[i][2] * displacement[2];
}

int Scenario::project(const vpHomogeneousMatrix &M, vpColVector &s, vpColVector &chi) const
{
  return projectPoints(points, M, s, chi);
}

void Scenario::validate() const
{
  if (points.getCols() != 3)
    throw std::invalid_argument("target.points: expected N rows of (X, Y, Z), got " + std::to_string(points.getCols()) +
                                " columns");
  if (pointCount() < 3)
    throw std::invalid_argument("target.points: at least 3 points are needed to constrain the 6 DOF, got " +
                                std::to_string(pointCount()));
  if (pointCount() > kMaxPoints)
    throw std::invalid_argument("target.points: at most " + std::to_string(kMaxPoints) + " points, got " +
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
                                formatNumber(displacementTime));
  ServoSettings::validate();
  robot.validate();
  requirePositive(duration, "simulation.duration");
  requirePositive(stopTolerance, "simulation.stop_tolerance");
  requirePositive(stopSpeed, "simulation.stop_speed");
  requirePositive(stopHold, "simulation.stop_hold");
  if (!(convergedTolerance > 0 && convergedTolerance < 1))
    throw std::invalid_argument("simulation.converged_tolerance must lie in (0, 1), got " +
                                formatNumber(convergedTolerance));
  if (!(cameraLatency >= 0) || !std::isfinite(cameraLatency))
    throw std::invalid_argument("camera.latency must be a time >= 0 (s), got " + formatNumber(cameraLatency));
  if (cameraLatency > maxLatency)
    throw std::invalid_argument("camera.latency = " + formatNumber(cameraLatency) + " s is beyond tracking.max_latency = " +
                                formatNumber(maxLatency) + " s, the history the servo keeps to use a late frame");
  if (!(geometricRate >= 0) || !std::isfinite(geometricRate))
    throw std::invalid_argument("camera.geometric_rate must be frames per second >= 0 (0: every control period), got " +
                                formatNumber(geometricRate));
  if (geometricRate * dt > 1 + 1e-9)
    throw std::invalid_argument("camera.geometric_rate = " + formatNumber(geometricRate) +
                                " /s is faster than the control loop (1 / simulation.dt = " + formatNumber(1 / dt) +
                                " /s): a frame is read at a control period");
  if (!(periodJitter >= 0 && periodJitter <= 0.5))
    throw std::invalid_argument("simulation.period_jitter must lie in [0, 0.5], got " + formatNumber(periodJitter));
  // a frame reaches the servo at the first period after its arrival: the oldest it can be there
  // is the latency rounded up to the periods (nominal ones), or, jittered, the latency and up to
  // two of the longest periods (the one it arrives in, and the one whose end the servo's now is)
  if (cameraLatency > 0) {
    const double oldest = periodJitter > 0 ? cameraLatency + 2 * dt * (1 + periodJitter)
                                           : std::ceil(cameraLatency / dt - 1e-9) * dt;
    if (oldest > maxLatency * (1 + 1e-9))
      throw std::invalid_argument(
          "camera.latency = " + formatNumber(cameraLatency) + " s: a frame reaches the servo up to " +
          formatNumber(oldest) + " s after its exposure (at the first period after it arrives" +
          (periodJitter > 0 ? ", periods up to simulation.dt (1 + simulation.period_jitter)" : "") +
          "), beyond tracking.max_latency = " + formatNumber(maxLatency) + " s: raise tracking.max_latency to " +
          formatNumber(oldest) + " s or more");
  }
  if (duration < dt)
    throw std::invalid_argument("simulation.duration must be at least simulation.dt");
  const double steps = std::round(duration / dt);
  if (steps > kMaxSteps) {
    std::ostringstream msg;
    msg << "simulation.duration / simulation.dt = " << steps << " steps, beyond the " << kMaxSteps
        << " a run may take; lengthen simulation.dt or shorten simulation.duration";
    throw std::invalid_argument(msg.str());
  }
  // what the kept series need: t, nu, nu_true, z, indicator, u, pose (6 each), s and s_true (2N), chi and
  // chi_hat (N), the joints and their margins (6 each), phase, active, frame
  const double bytes = recordEvery ? (steps / recordEvery + 1) * (8.0 * (5 + 6 + 6 + 6 * pointCount() + 12) + 12) : 0;
  if (bytes > kMaxRecordBytes) {
    std::ostringstream msg;
    msg << "simulation.record_every = " << recordEvery << ": keeping the series of " << steps << " steps needs "
        << bytes / 1e9 << " GB; set simulation.record_every higher (0: only the metrics) or shorten the run";
    throw std::invalid_argument(msg.str());
  }
  checkTargetGeometry();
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
  vpColVector sStar, chiStar;
  project(cdMo, sStar, chiStar);
  project(cMo, s, chi);
  if ((s - sStar).frobeniusNorm() == 0)
    throw std::invalid_argument("poses.initial: equals poses.desired (nu0 = 0): nothing to servo");
  for (unsigned int i = 0; i < chiStar.size(); ++i)
    if (chiStar[i] > maxInverseDepth || chi[i] > maxInverseDepth)
      throw std::invalid_argument("poses: point " + std::to_string(i) + " is closer than 1 / limits.max_inverse_depth");
  if (robot.kind != RobotKind::FreeCamera) {
    try {
      makeRobot(robot, cMo); // throws naming the key for settings out of range (robot.joints beyond a limit)
    } catch (const UnreachablePose &) {
      // not an error of the scenario: the case ends "unreachable"
    }
  }
}

void Scenario::checkTargetGeometry() const
{
  // O(N): the extent from the bounding box, coincident points by hashing them into cells of the
  // tolerance (a point can only coincide with one in its cell or a neighbouring one), collinear
  // points against the line through point 0 and the farthest from it.
  const unsigned int n = pointCount();
  double lo[3], hi[3];
  for (unsigned int j = 0; j < 3; ++j) {
    lo[j] = hi[j] = points[0][j];
    for (unsigned int i = 1; i < n; ++i) {
      lo[j] = std::min(lo[j], points[i][j]);
      hi[j] = std::max(hi[j], points[i][j]);
    }
  }
  const double extent = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const double tol = 1e-9 * extent;
  auto distance = [&](unsigned int a, unsigned int b) {
    return std::hypot(points[a][0] - points[b][0], points[a][1] - points[b][1], points[a][2] - points[b][2]);
  };
  if (!(tol > 0))
    throw std::invalid_argument("target.points: points 0 and 1 coincide");
  std::unordered_map<std::uint64_t, std::vector<unsigned int>> cells;
  auto cellOf = [&](unsigned int i, int dx, int dy, int dz) {
    // (p - lo) / tol <= extent / tol = 1e9: a cell's coordinates fit int64; hashed into one key
    const std::int64_t c[3] = {static_cast<std::int64_t>((points[i][0] - lo[0]) / tol) + dx,
                               static_cast<std::int64_t>((points[i][1] - lo[1]) / tol) + dy,
                               static_cast<std::int64_t>((points[i][2] - lo[2]) / tol) + dz};
    return (static_cast<std::uint64_t>(c[0] + 1) * 1000000007ULL) ^ (static_cast<std::uint64_t>(c[1] + 1) * 998244353ULL) ^
           (static_cast<std::uint64_t>(c[2] + 1) * 1000000009ULL * 31ULL);
  };
  for (unsigned int i = 0; i < n; ++i) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto found = cells.find(cellOf(i, dx, dy, dz));
          if (found == cells.end())
            continue;
          for (unsigned int j : found->second) // a hash collision only adds a pair to compare
            if (distance(i, j) <= tol)
              throw std::invalid_argument("target.points: points " + std::to_string(j) + " and " + std::to_string(i) +
                                          " coincide");
        }
    cells[cellOf(i, 0, 0, 0)].push_back(i);
  }
  // collinear: every point on the line through points 0 and the farthest from it
  unsigned int far = 0;
  for (unsigned int i = 1; i < n; ++i)
    if (distance(i, 0) > distance(far, 0))
      far = i;
  const double a[3] = {points[0][0], points[0][1], points[0][2]};
  double dir[3] = {points[far][0] - a[0], points[far][1] - a[1], points[far][2] - a[2]};
  const double length = std::hypot(dir[0], dir[1], dir[2]);
  for (double &d : dir)
    d /= length;
  double offLine = 0;
  for (unsigned int i = 0; i < n; ++i) {
    double p[3] = {points[i][0] - a[0], points[i][1] - a[1], points[i][2] - a[2]};
    const double along = p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2];
    for (unsigned int j = 0; j < 3; ++j)
      p[j] -= dir[j] * along;
    offLine = std::max(offLine, std::hypot(p[0], p[1], p[2]));
  }
  if (offLine <= 1e-6 * extent)
    throw std::invalid_argument("target.points: the points are collinear: they cannot constrain the 6 DOF");
}
} // namespace visp_active
