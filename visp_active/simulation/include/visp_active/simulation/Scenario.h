/*!
  \file Scenario.h
  \brief Parameters of one servoing experiment (defaults: data/paper.toml).
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/robots/Robot.h>
#include <visp_active/core/ServoSettings.h>
#include <visp_active/core/SfmModel.h>

namespace visp_active
{
/*!
  \struct Scenario
  \brief One servoing experiment: the target, the poses, the robot and the duration, plus the
  controller's ServoSettings (inherited: a scenario is also the settings of its ActiveServo).

  What the paper gives (Spica, Robuffo Giordano, Chaumette, Sect. IV): N = 4 point features, here
  the corners of a square, and the four cases. What the defaults chose (ours, data/paper.toml): a
  0.10 m square, cdMo = (0, 0, 0.5) m, cMo(0) = (0.05, -0.03, 0.65) m with theta-u (10, -15, 30)
  deg, 12 s, and the gains of ServoSettings.

  The comment after each member names its key in the TOML configuration ("section.key").
*/
struct Scenario : ServoSettings {
  vpMatrix points;                 //!< target.points: N x 3 object-frame coordinates (m), N >= 3
  vpHomogeneousMatrix cdMo;        //!< poses.desired
  vpHomogeneousMatrix cMo;         //!< poses.initial
  double duration = 12;            //!< simulation.duration (s)
  /*! simulation.record_every: keep the time series every this many steps (1: every step; 0: only
      the metrics, for studies). */
  unsigned int recordEvery = 1;
  /*! simulation.early_stop: end a run once it has converged (see CaseSimulation). */
  bool earlyStop = false;
  double stopTolerance = 1e-4;     //!< simulation.stop_tolerance: converged when nu <= this times nu0
  double stopSpeed = 1e-4;         //!< simulation.stop_speed: and |u| <= this (m/s and rad/s together)
  double stopHold = 0.5;           //!< simulation.stop_hold: for this long (s)
  /*! simulation.converged_tolerance: a completed run converged when nu_final <= this times nu0
      (5e-3: image mode's threshold, within the detector's sub-pixel bias; geometric runs reach 1e-6). */
  double convergedTolerance = 5e-3;
  /*! simulation.period_jitter: each control period is drawn uniformly in [(1 - j) dt, (1 + j) dt]
      (from simulation.seed), the loop of a real-time system that does not keep its period; the run
      still takes duration / dt periods. 0: every period is dt. In [0, 0.5]. */
  double periodJitter = 0;
  /*! camera.latency: seconds from a frame's exposure to its arrival at the servo, which
      CaseSimulation delivers it that much later, stamped with its exposure time (at most
      tracking.max_latency, the history the servo keeps). 0: on time. */
  double cameraLatency = 0;
  /*! camera.geometric_rate: frames per second of the exact features of a geometric run (CaseSimulation's
      default sensor, a GeometricSensor at this rate), the loop of a camera without its image. 0 (the
      default): a measurement every control period, the paper's setting. At most 1 / dt. */
  double geometricRate = 0;
  unsigned int simulationSeed = 1; //!< simulation.seed: of the simulation's random draws (the period jitter)
  /*! target.displacement: at displacementTime the target moves by this (m, object frame, 3). */
  vpColVector displacement = vpColVector(3, 0.0);
  double displacementTime;         //!< target.displacement_time (s); NaN: the target never moves
  RobotSettings robot;             //!< robot.*: the robot carrying the camera

  /*! The default scenario. */
  Scenario();

  /*! Pose from translation (m) and theta-u rotation (degrees), ViSP's (tx, ty, tz, tux, tuy, tuz) order. */
  static vpHomogeneousMatrix poseFromDegrees(double tx, double ty, double tz, double rx, double ry, double rz);

  /*! Inverse of poseFromDegrees: (tx, ty, tz, rx, ry, rz), metres and theta-u degrees (vpPoseVector). */
  static vpColVector poseToDegrees(const vpHomogeneousMatrix &M);

  /*! True when the target has been displaced by time t. */
  bool displacedAt(double t) const { return t >= displacementTime; }
  /*! The camera pose from the target at time t, given the pose cMo from where the target started:
      cMo T(displacement) once displaced, cMo before. */
  vpHomogeneousMatrix seenFrom(const vpHomogeneousMatrix &cMo, double t) const;
  /*! The same into \p out, without allocating. */
  void seenFrom(const vpHomogeneousMatrix &cMo, double t, vpHomogeneousMatrix &out) const;

  /*! The most control steps a run may take. */
  static constexpr double kMaxSteps = 1e9, kMaxRecordBytes = 4e9; //!< the most bytes its kept series may need
  /*! The most target points (SfmModel::kMaxPoints). */
  static constexpr unsigned int kMaxPoints = SfmModel::kMaxPoints;

  /*! Number of points N. */
  unsigned int pointCount() const { return points.getRows(); }

  /*!
    Exact projection of the target at pose cMo: s (2N, normalized) and chi = 1/Z (N).
    \return the index of the first point with Z <= 0 (s and chi then incomplete), or -1.
  */
  int project(const vpHomogeneousMatrix &cMo, vpColVector &s, vpColVector &chi) const;

  /*! Throws std::invalid_argument naming the offending key when a parameter is out of range
      (ServoSettings::validate, RobotSettings::validate), when the points cannot constrain the 6 DOF
      (N < 3, coincident or collinear points), when a point is behind the camera at the initial or
      desired pose, when the two poses are the same, or when the run would not fit in memory. An
      initial pose the robot cannot reach is not an error of the scenario: the case ends
      "unreachable" (CaseSimulation). */
  void validate() const;

private:
  void checkTargetGeometry() const;
};
} // namespace visp_active
