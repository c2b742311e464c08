/*!
  \file CaseSimulation.h
  \brief One of the paper's four experimental cases (Sect. IV), simulated with exact projection.
*/
#pragma once

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/simulation/CaseMetrics.h>
#include <visp_active/core/FeatureSensor.h>
#include <visp_active/recording/SequenceRecorder.h>
#include <visp_active/robots/Robot.h>
#include <visp_active/simulation/Scenario.h>

namespace visp_active
{
class ExclusiveUse;

/*! The paper's cases; the values are the paper's numbering. */
enum class Case {
  Active = 1,   //!< law (4) + active term + switching to (3), observer on (blue)
  Observer = 2, //!< law (3), observer on, no optimisation (red)
  Constant = 3, //!< law (3), chi_hat = chi* at the desired pose, observer off (green)
  Truth = 4     //!< law (3), chi_hat = chi, the ground truth (black)
};

/*! "active", "observer", "constant" or "truth". */
std::string caseName(Case c);
/*! The control law of a case: ControlLaw::Active for case 1, Classical otherwise. */
ControlLaw caseLaw(Case c);
/*! The depth source of a case: the observer (1, 2), chi* (3), the truth (4). */
DepthSource caseDepthSource(Case c);

/*!
  \struct CaseLog
  \brief Time histories of a run, one sample per recorded control step k = 0, n, 2n, ... (n =
  Scenario::recordEvery; none when 0), row-major, and its metrics, always.
*/
struct CaseLog {
  unsigned int pointCount = 0;   //!< N, the number of points (the 2N and N per sample below)
  std::vector<double> t;         //!< time (s)
  std::vector<double> nu;        //!< ||s - s*|| of the last measured features (held between frames)
  std::vector<double> nuTrue;    //!< ||s - s*|| of the exact projection
  std::vector<double> zNorm;     //!< ||chi - chi_hat||, chi_hat being what the law uses
  std::vector<int> phase;        //!< Phase as int: 0 norm, 1 align, 2 classical
  std::vector<int> active;       //!< 1 while the active term is on
  std::vector<int> frame;        //!< 1 at the steps where a new measurement came in
  std::vector<double> indicator; //!< ActivationCriterion::indicator() (case 1; NaN otherwise)
  std::vector<double> u;         //!< twist (v, w), 6 per sample
  std::vector<double> s;         //!< features the law used (measured or predicted), 2N per sample
  std::vector<double> sTrue;     //!< exact projection, 2N per sample
  std::vector<double> chi;       //!< true inverse depths, N per sample
  std::vector<double> chiHat;    //!< inverse depths the law uses, N per sample
  std::vector<double> pose;      //!< cMo as (t, theta-u), 6 per sample
  std::vector<double> joints;    //!< joint positions (rad), 6 per sample; empty for a robot without joints
  std::vector<double> jointMargins; //!< distance of each joint to its nearest limit (rad), 6 per sample
  double minJointMargin;         //!< smallest distance of a joint to its limit over the run, the last pose included (rad; NaN without joints)
  int minMarginJoint = -1;       //!< the joint (0-5) of minJointMargin, -1 without joints
  std::string robot;             //!< Robot::name()
  /*! "running", "completed", "unreachable", "point_behind_camera", "target_lost", "diverged", "joint_limit"
      or "singularity" */
  std::string status;
  std::string message;           //!< detail when status is not "completed"
  double tSwitch;                //!< time law (4) was left (NaN outside case 1 or if never)
  double tClassical;             //!< time law (3) took over in case 1 (NaN otherwise)
  bool alignmentForced = false;  //!< true when the nu_f safeguard ended the alignment phase
  double tLost;                  //!< time the target was declared lost (NaN if never)
  CaseMetrics metrics;           //!< the figures of metrics.json, whatever is recorded

  /*! Number of samples. */
  size_t size() const { return t.size(); }
};

/*!
  \class CaseSimulation
  \brief One case of the paper's experiment as a loop sensor -> controller -> robot: a
  FeatureSensor measures from the robot's camera pose, ActiveServo computes the next command from
  the measurement (if one came in) and the twist the robot executed, and the Robot moves. It has
  no control logic of its own; it wires the three, keeps the ground truth and logs.

  The fixed integration scheme: at step k, measure s_k at pose k; the servo computes u'_k and the
  observer's derivatives with the executed u_k; the robot moves by u_k for the period h_{k+1} (the
  free camera: cMo <- exp(u_k h)^-1 cMo, the SE(3) exponential); then the command u_{k+1} = u_k +
  dt u'_k goes to the robot, and the servo's next update carries s_hat and chi_hat over h_{k+1}
  with explicit Euler. h is dt, or with Scenario::periodJitter drawn in [(1 - j) dt, (1 + j) dt].

  With a camera latency (Scenario::cameraLatency) each frame reaches the servo that much after its
  exposure, at the first step at or after it, stamped with the exposure time; the servo uses it
  there (ActiveServo). At most one frame is delivered per step.

  The run ends "completed" after duration / dt steps, "target_lost" once the servo has braked to
  rest without measurements, "point_behind_camera", "diverged" (the servo's ServoStatus::Diverged:
  a non-finite value, law (4) singular, a command beyond limits.max_speed or
  limits.max_rotation_speed, an inverse-depth estimate outside (0, limits.max_inverse_depth]), with
  the robot's own status ("joint_limit", "singularity"), or before its first step "unreachable"
  when the robot cannot take the camera to the initial pose. The robot's limits
  (Robot::motionLimits) go to the servo at every step.

  With Scenario::earlyStop a converged run ends "completed" before duration, once, for
  Scenario::stopHold seconds, nu <= stopTolerance nu0 and |u| <= stopSpeed with the servo in its
  final phase (law (3), the optimisation off, not braking), after 3 s and after the target has
  moved: at rest the observer is no longer excited and nothing changes but the last digits, so
  every time metric has already fallen; the final values are those at the stop
  (CaseMetrics::earlyStop). With a sensor whose features carry an error (FeatureSensor::errorFloor
  > 0, image mode) nu and the twist never reach those tolerances: the run stops once nu has stayed
  within CaseMetrics::kFloorBand times the floor for stopHold seconds, in the same phase, and nu
  and the estimate are stationary: their drift over the hold (nu's from the mean of its first
  half to that of its second), continued to the run's end, would move nu by at most the floor and
  the estimate by at most stopTolerance of its norm (otherwise the hold starts again).

  With a SequenceRecorder the run is recorded as it goes (docs/recordings.md): each step's time,
  period and the twist given to the servo (twists.csv), each frame at its exposure (frames.csv:
  the measured features, or the sensor's image for SequenceRecorder::Frames::Images; a dropped
  frame is not there) and the pose the target is seen from (poses.csv). SequenceReplay replays it
  to the same estimates and commands.
*/
class CaseSimulation
{
public:
  /*! Validates the scenario (std::invalid_argument naming the key) and sets the initial state.
      Without a sensor the features are the exact projection at every step (geometric mode);
      without a robot, the scenario's (Scenario::robot) starts at Scenario::cMo, and when it cannot
      the run has ended "unreachable" (step() returns false). A sensor later than the servo's
      tracking.max_latency is refused. A \p recorder must be new (no rows) and its header the
      run's: the scenario's points, desired features (and depths, if given), dt and latency, the
      sensor's rate; Frames::Images needs an image sensor (std::invalid_argument otherwise). */
  CaseSimulation(const Scenario &scenario, Case c, std::shared_ptr<FeatureSensor> sensor = nullptr,
                 std::shared_ptr<Robot> robot = nullptr, std::shared_ptr<SequenceRecorder> recorder = nullptr);

  /*! Advances one control step; returns false once the run has ended. */
  bool step();
  /*! Runs to the end and returns the log. One thread at a time: while it runs, the simulation,
      its servo, sensor and robot are taken (ExclusiveUse), and another thread's run() of any of
      them throws std::runtime_error. */
  const CaseLog &run();
  /*! Up to \p n steps, under the same rule; returns how many ran (fewer once the run ended). */
  unsigned int runSteps(unsigned int n);
  /*! Runs to the end under the same rule, asking \p keepGoing every \p every steps whether to go
      on: false stops the run there (it can be resumed) and is returned; true once the run ended.
      The bindings pass a check of the interpreter's signals, so that Ctrl-C stops a long run. */
  bool run(const std::function<bool()> &keepGoing, unsigned int every = kStepsBetweenChecks);
  /*! Steps between two questions of run(keepGoing): 10 ms of 1 kHz control. */
  static constexpr unsigned int kStepsBetweenChecks = 10000;

  /*! The log so far (complete once the run has ended). */
  const CaseLog &log() const { return m_log; }
  /*! The scenario it runs (validated). */
  const Scenario &scenario() const { return m_scenario; }
  /*! Which of the paper's cases it runs. */
  Case caseId() const { return m_case; }
  /*! Desired features s* (2N). */
  const vpColVector &desiredFeatures() const { return m_servo.desiredFeatures(); }
  /*! Current camera pose cMo (the initial pose when unreachable). */
  vpHomogeneousMatrix pose() const { return m_robot ? m_robot->cMo() : m_scenario.cMo; }
  /*! The twist the robot executes now, u_k. */
  const vpColVector &twist() const { return m_robot ? m_robot->velocity() : m_zeroTwist; }
  /*! The time of the next step (s). */
  double time() const { return m_time; }
  /*! Control steps K = round(duration / dt); the log holds K + 1 samples. */
  unsigned int stepCount() const { return m_steps; }
  /*! The feature source. */
  const std::shared_ptr<FeatureSensor> &sensor() const { return m_sensor; }
  /*! The controller. */
  const ActiveServo &servo() const { return m_servo; }
  /*! The robot (nullptr when unreachable). */
  const std::shared_ptr<Robot> &robot() const { return m_robot; }
  /*! The recorder (nullptr when the run is not recorded). */
  const std::shared_ptr<SequenceRecorder> &recorder() const { return m_recorder; }

private:
  // A step's parts, in their order: the truth seen from the robot's pose (false: the run ended,
  // the robot stopped or a point behind the camera); the sensor's frame, delivered now or sent on
  // its way (latency), true when one reaches the servo (its exposure time in stamp); the
  // recorder's period; the servo's update; the metrics and the log, returning nu; the end of the
  // run (true: ended); the robot moved over the next period.
  bool seeTheTarget(double t);
  bool sense(double t, double &stamp);
  void sendOnItsWay(double t);
  void recordPeriod(double t, const vpColVector &u);
  void control(double t, bool fresh, double stamp, const vpColVector &u);
  double account(double t, bool fresh, const vpColVector &u);
  bool ended(double t, double nu, const vpColVector &u);
  void startHold(double t);
  void advance();
  // The sensor's measurement into m_measured, its size checked (std::invalid_argument).
  bool measure(const vpHomogeneousMatrix &cMo);
  void checkRecorder() const;
  void recordFrame(double t, bool found);
  // The simulation, its log, servo (observer, switching, criterion), sensor and robot, taken for
  // this thread while the result lives (a run's rule: ExclusiveUse).
  ExclusiveUse takeForThisThread();
  std::shared_ptr<Robot> robotOrUnreachable(std::shared_ptr<Robot> robot);
  void deliver(double t, vpColVector &s, double &stamp, bool &fresh);
  double nextPeriod();
  void finish(const std::string &status, const std::string &message);
  void recordJointMargins();
  bool converged(double t, double nu, const vpColVector &u);
  void record(double t, double nu, double nuTrue, double z, bool fresh, const vpColVector &u,
              const vpHomogeneousMatrix &cMo);

  Scenario m_scenario;
  Case m_case;
  std::string m_unreachable; // why the robot cannot start, if it cannot (before m_robot: set by its initialiser)
  std::shared_ptr<FeatureSensor> m_sensor;
  std::shared_ptr<Robot> m_robot;
  std::shared_ptr<SequenceRecorder> m_recorder;
  ActiveServo m_servo;
  // the step's storage, sized once
  vpColVector m_sTrue, m_chi, m_measured, m_zeroTwist;
  vpHomogeneousMatrix m_cMoSeen;
  vpRotationMatrix m_R;
  vpThetaUVector m_tu;
  MotionLimits m_limits;
  // frames on their way to the servo (latency): a ring of (exposure time, 2N features)
  std::vector<double> m_pending;
  unsigned int m_pendingSlots = 0, m_pendingCount = 0, m_pendingHead = 0;
  std::mt19937 m_jitterRng;
  unsigned int m_k = 0, m_steps;
  double m_time = 0, m_timeOffset = 0, m_period, m_settledSince;
  // the hold of the early stop: the estimate when it began, nu summed over its two halves
  vpColVector m_settledChiHat;
  double m_holdNuSum[2] = {0, 0};
  unsigned int m_holdSteps[2] = {0, 0};
  CaseMetrics m_metrics;
  CaseLog m_log;
};
} // namespace visp_active
