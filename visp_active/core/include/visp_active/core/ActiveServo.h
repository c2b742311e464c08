/*!
  \file ActiveServo.h
  \brief The paper's whole controller: observer (2), laws (3) and (4), active term, switching,
  activation and the prediction between frames, for any ViSP loop to drive.
*/
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>

#include <visp_active/core/ActivationCriterion.h>
#include <visp_active/core/ActiveCost.h>
#include <visp_active/core/AlignmentTask.h>
#include <visp_active/core/MotionLimits.h>
#include <visp_active/core/NormTask.h>
#include <visp_active/core/Observer.h>
#include <visp_active/core/OrbitExcitation.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/core/ServoSettings.h>
#include <visp_active/core/SwitchingPhases.h>
#include <visp_active/core/TwistProjection.h>

namespace visp_active
{
/*! The control law of ActiveServo (paper Sect. IV). */
enum class ControlLaw {
  Active,   //!< norm law (4) with the active term while the estimate is poor, alignment, then (3) (case 1)
  Classical //!< the classical law (3) throughout (cases 2, 3, 4)
};

/*! Where the inverse depths chi of the interaction matrix come from. */
enum class DepthSource {
  Observer, //!< the observer of eq. (2), started at chi_hat0 at the first measurement (cases 1, 2)
  Constant, //!< chi* at the desired pose, constant (case 3)
  External  //!< given by the caller at each period, setTrueDepths() (case 4: the ground truth)
};

/*! What ActiveServo is doing; in every state but Ok it brakes, \f$ \dot{\mathbf{u}} = -b\,\mathbf{u} \f$. */
enum class ServoStatus {
  Ok,         //!< servoing
  Braking,    //!< no measurement yet: holding still until the first one (however long, or startup_timeout)
  TargetLost, //!< no measurement for tracking.lost_timeout (or none for startup_timeout): braking to rest, for good
  Diverged    //!< an estimate or the command left its bounds (limits.*), or a law became singular: for good
};

/*! "ok", "braking", "target_lost" or "diverged". */
std::string servoStatusName(ServoStatus status);

/*!
  \class ActiveServo
  \brief IBVS coupled with active structure from motion (Spica, Robuffo Giordano, Chaumette), in
  the manner of vpServo: it knows nothing of the robot or the camera, it takes features and the
  executed twist, and returns the next velocity command.

  **It is acceleration-level.** The law gives \f$ \dot{\mathbf{u}} \f$, and the command is the twist
  at the next period, \f$ \mathbf{u}_{k+1} = \mathbf{u}_k + dt\,\dot{\mathbf{u}}_k \f$ (dt =
  ServoSettings::dt, the nominal period: the next one is not known yet). So the twist passed to
  update() must be the one the robot actually executed over the last period, after its own
  limits (vpRobot::getVelocity(), or the last command where the robot follows it exactly): the
  laws differentiate it.

  At each period, given the time h that actually elapsed since the previous one (dt by default):
  - the observer (2) (DepthSource::Observer) and the feature prediction are carried over h;
  - the features: a new measurement if one came in, otherwise the prediction
    \f$ \mathbf{s} \leftarrow \mathbf{s} + \mathbf{L}(\mathbf{s}, \boldsymbol\chi)\mathbf{u}\,h \f$ from the last one;
  - a measurement at every period is eq. (2) itself; from a slower camera each one corrects the
    estimates for the time since the previous one (Observer::correct, exact at any frame rate);
  - **a late measurement** (its stamp, the exposure time, earlier than now) is used for what it is:
    the servo keeps the last tracking.max_latency seconds of its observer's states and of the
    twists, corrects the state at the stamp with the innovation against the prediction there, and
    carries the estimates and the measured features from the stamp to now through the twists
    executed since. Stamps older than the previous measurement's, older than that history, or
    later than now are refused (std::invalid_argument naming the times);
  - the law gives \f$ \dot{\mathbf{u}}_k \f$: eq. (3), or for ControlLaw::Active eq. (4) with
    \f$ \mathbf{r} = k\nabla\mathcal{V} \f$ while the ActivationCriterion is on, then the alignment phase
    and eq. (3) (SwitchingPhases);
  - the command \f$ \mathbf{u}_{k+1} \f$ is bounded (ServoSettings::maxTranslationSpeed,
    maxRotationSpeed, and the rates of setMotionLimits()): the part in the null space of the main
    task gives way first, then the whole twist is scaled.

  No exception leaves update() for what the run does (an estimate leaving (0, limits.max_inverse_depth],
  a command beyond limits.max_speed or limits.max_rotation_speed, a singular law): the servo brakes
  and status() says why (ServoStatus::Diverged, message()). Without a measurement for
  lostTimeout seconds it brakes too (ServoStatus::TargetLost); before the first one it brakes and
  waits (ServoStatus::Braking), however long unless ServoSettings::startupTimeout bounds the wait.
  Only calls that cannot be used are refused, with std::invalid_argument, and leave the servo as
  it was.

  The loop of examples/servo-camera (built and run by `make test`), with ViSP's vpSimulatorCamera,
  whose executed twist is the last command after its saturation (it has no getVelocity(); with a
  real vpRobot pass vpRobot::getVelocity(vpRobot::CAMERA_FRAME)):
  \snippet servo-camera/main.cpp loop
  The loop passes its own clock's times (updateAt(); the servo's origin is the first accepted now):
  a late camera passes each frame's exposure time as its stamp, and a period that jitters is the
  time between two nows. An arm passes its limits first (examples/servo-viper850):
  \code
  const double now = vpTime::measureTimeSecond();
  robot.motionLimits(limits);          // visp_active::MotionLimits, the arm's at its configuration
  servo.setMotionLimits(limits);
  servo.updateAt(now, features, exposure, robot.velocity());
  \endcode
  update() with periods runs the servo on its own clock instead (the sum of the periods from 0 at
  its first update), as a simulation does.
*/
class ActiveServo
{
public:
  /*!
    \param sStar desired features s* (2N, normalized, N >= 3),
    \param chiStar inverse depths at the desired pose (N): the constant of DepthSource::Constant;
    may be empty for the other sources,
    \param law the control law, \param depth where the inverse depths of the laws come from,
    \param settings gains and switches (ServoSettings::validate).
    Throws std::invalid_argument naming the setting when one is out of range.
  */
  ActiveServo(const vpColVector &sStar, const vpColVector &chiStar, ControlLaw law, DepthSource depth,
              const ServoSettings &settings = ServoSettings());
  /*! From the desired features as ViSP's vpFeaturePoint (x, y, Z): s* and chi* = 1/Z. */
  ActiveServo(const std::vector<vpFeaturePoint> &desired, ControlLaw law, DepthSource depth,
              const ServoSettings &settings = ServoSettings());

  /*! Nominal time between measurements (s), 0 when one comes every period (the default): a
      measurement's correction covers at most this plus dt, so that after dropped frames it stays
      what the camera's rate makes it. */
  void setMeasurementPeriod(double period);

  /*! chi given from outside (N): the depths of DepthSource::External, and the truth
      ActivationCriterion::Mode::Oracle compares the estimate with. Call before update(). */
  void setTrueDepths(const vpColVector &chi);

  /*! The robot's limits at this period (see MotionLimits), for the next update(); an empty
      MotionLimits removes them. Throws std::invalid_argument (MotionLimits::validate). */
  void setMotionLimits(const MotionLimits &limits);

  /*!
    One control period on the servo's own clock with a new measurement s (2N) exposed at time
    \p stamp (time() after this period: stamp <= time(); earlier for a late frame), and the twist u
    (6) the robot executed over the last period. \p period: the time elapsed since the previous
    update (s; 0: ServoSettings::dt), ignored at the first update, whose time is 0. A loop with a
    clock of its own calls updateAt() instead. Returns command().
  */
  const vpColVector &update(const vpColVector &s, double stamp, const vpColVector &u, double period = 0);
  /*! The same with the features as vpFeaturePoint (their x, y). */
  const vpColVector &update(const std::vector<vpFeaturePoint> &s, double stamp, const vpColVector &u,
                            double period = 0);
  /*! One control period without a measurement (between frames). Returns command(). */
  const vpColVector &update(const vpColVector &u, double period = 0);

  /*!
    One control period on the caller's clock: \p now is this period's time as the loop reads it
    (vpTime::measureTimeSecond(), a camera driver's clock: any origin), \p stamp the measurement's
    exposure time on the same clock (<= now; earlier for a late frame), u the twist executed over
    the last period. The servo's origin is the now of its first accepted period; every later period
    lasts now minus the previous accepted period's now, so a refused call (std::invalid_argument)
    costs nothing: the next valid now and stamps are accepted. Inside, times are relative to the
    origin: the stamp tolerance does not grow with an epoch clock (it is 1e-9 s per second since the
    origin plus the resolution of the clock's readings, 4.8e-7 s at 1.7e9 s), and a period within
    that resolution of ServoSettings::dt is dt. A servo runs on one clock: once its first period was
    updateAt(), update() is refused, and the other way round. time(), lastMeasurementTime() and
    lostTime() are on the caller's clock; switching() counts from the origin. Returns command().
  */
  const vpColVector &updateAt(double now, const vpColVector &s, double stamp, const vpColVector &u);
  /*! The same with the features as vpFeaturePoint (their x, y). */
  const vpColVector &updateAt(double now, const std::vector<vpFeaturePoint> &s, double stamp, const vpColVector &u);
  /*! One control period at \p now on the caller's clock without a measurement (between frames). */
  const vpColVector &updateAt(double now, const vpColVector &u);

  /*! Velocity command for the coming period (6): \f$ \mathbf{u}_k + dt\,\dot{\mathbf{u}}_k \f$, bounded. */
  const vpColVector &command() const { return m_command; }
  /*! \f$ \dot{\mathbf{u}}_k \f$ of the last period (6), before the bounds. */
  const vpColVector &acceleration() const { return m_uDot; }
  /*! Time of the last period (s): on the servo's own clock (update()) the sum of the periods, k dt
      when all are nominal; on the caller's (updateAt()) the now it passed. */
  double time() const { return m_origin + m_time; }
  /*! The caller's time of the servo's first period (0 on the servo's own clock): the origin of
      switching()'s times. */
  double origin() const { return m_origin; }
  /*! Periods done. */
  unsigned int periods() const { return m_k; }

  /*! What the servo is doing; every state but ServoStatus::Ok brakes. */
  ServoStatus status() const;
  /*! Why it diverged or lost the target (empty while Ok). */
  const std::string &message() const { return m_message; }

  /*! The phase the last period used: Phase::Classical throughout for ControlLaw::Classical. */
  Phase phase() const;
  /*! True when the active term was on in the last period. */
  bool active() const { return m_active; }
  /*! The activation indicator of the last period (ControlLaw::Active), see ActivationCriterion. */
  double activationIndicator() const { return m_criterion.indicator(); }
  /*! Mean excitation \f$ \sigma^2 = \frac1N\sum_i\sigma_i^2 \f$ at the last period (0 without observer). */
  double sigmaSquared() const;
  /*! The inverse depths the laws used in the last period (N). */
  const vpColVector &chiHat() const { return m_chiLaw; }
  /*! The features the laws used in the last period, measured (carried to now when late) or predicted
      (2N; empty before the first measurement). */
  const vpColVector &features() const { return m_s; }
  /*! The last measurement as it was taken, at lastMeasurementTime() (2N; empty before the first). */
  const vpColVector &lastMeasurement() const { return m_sMeasured; }
  /*! \f$ \mathbf{e} = \mathbf{s} - \mathbf{s}^* \f$ of the last period (2N; empty before the first measurement). */
  const vpColVector &error() const { return m_e; }
  /*! \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$ of the last period (2N). */
  const vpColVector &errorRate() const { return m_eDot; }
  /*! The features expected at the next period, \f$ \mathbf{s} + \dot{\mathbf{e}}\,dt \f$ (2N; empty before
      the first measurement): where a tracker may look for them. */
  const vpColVector &predictedFeatures() const { return m_sPredicted; }
  /*! \f$ \nu = \|\mathbf{e}\| \f$ of the last period; NaN before the first measurement. */
  double nu() const;
  /*! The desired features s* (2N). */
  const vpColVector &desiredFeatures() const { return m_sStar; }

  /*! True once a measurement came in. */
  bool measured() const { return m_measuredOnce; }
  /*! True while braking: status() is not ServoStatus::Ok. */
  bool braking() const { return status() != ServoStatus::Ok; }
  /*! True once no measurement came for lostTimeout, or none at all for startupTimeout (then for good). */
  bool targetLost() const { return m_lost; }
  /*! Time the target was declared lost (NaN if never). */
  double lostTime() const { return m_origin + m_lostTime; }
  /*! Time stamp of the last measurement (a frame within the stamp tolerance of now counts as now). */
  double lastMeasurementTime() const { return m_origin + m_lastMeasurement; }
  /*! The switching phases (times of the switches, forced alignment). */
  const SwitchingPhases &switching() const { return m_phases; }
  /*! The observer (nullptr unless DepthSource::Observer). */
  const Observer *observer() const { return m_observer.get(); }
  /*! The activation criterion (ControlLaw::Active). */
  const ActivationCriterion &criterion() const { return m_criterion; }

  /*! Periods whose command the bounded excitation (ExcitationMode::Bounded) projected within the
      bounds (TwistProjection). */
  unsigned int boundedPeriods() const { return m_boundedPeriods; }
  /*! Periods of the bounded excitation that fell back on the gradient law under the bounds: the
      main task alone broke a bound, or the projection failed. */
  unsigned int excitationFallbacks() const { return m_fallbacks; }
  /*! The bounded excitation's orbit (its direction, the speed the bounds let it reach). */
  const OrbitExcitation &orbit() const { return m_orbit; }
  /*! The bounded excitation's projection and the bounds of its last period. */
  const TwistProjection &projection() const { return m_projection; }

  /*! The control law it was built with. */
  ControlLaw law() const { return m_law; }
  /*! Where the inverse depths of the laws come from. */
  DepthSource depthSource() const { return m_depth; }
  /*! The gains and switches it was built with. */
  const ServoSettings &settings() const { return m_settings; }

private:
  const vpColVector &period(const vpColVector *s, double stamp, const vpColVector &u, double period);
  const vpColVector &callersPeriod(double now, const vpColVector *s, double stamp, const vpColVector &u);
  void checkMeasurement(const vpColVector &s, double stamp) const;
  void requireOwnClock() const;
  double stampTolerance(double now) const;
  static std::string formatTime(double t);                      // to the microsecond on an epoch clock
  void checkStamp(double stamp, double now) const;
  void advance(double h);                                        // carries the state over the elapsed period
  void takeMeasurement(const vpColVector &s, double stamp, const vpColVector &u);
  double replayFrom(const vpColVector &s, double stamp);         // a late measurement; the stamp it used
  void correctObserver(const vpColVector &s, const vpColVector &u, double stamp);
  void remember(const vpColVector &u);                           // the history for late measurements
  void lawAcceleration(const vpColVector &u, bool fresh);        // into m_uDot; fresh: a measurement came in
  void gradientAcceleration(const vpColVector &u);               // the active term of ExcitationMode::Gradient
  void boundedAcceleration(const vpColVector &u);                // of ExcitationMode::Bounded
  void dampedAlignment(const vpColVector &u);                    // its idle norm law and alignment phase
  void swirlLimiter(const vpColVector &u);
  void setBounds();                                              // the projection's rows of this period
  void mainTwist(const vpColVector &u, const vpColVector &acceleration); // m_mainTwist: (I - P)(u + dt a)
  bool feasibleStart(const vpColVector &u);                      // m_feasible for the projection; false: none
  void addSeed(const vpColVector &u, vpColVector &r);
  void addLimitAvoidance(vpColVector &r) const;
  void orbitExcitation(const vpColVector &u, vpColVector &r);
  void bound(const vpColVector &u);                              // m_command within the bounds
  bool checkDivergence();                                        // sets Diverged; true if so
  void diverge(const std::string &message);

  ServoSettings m_settings;
  ControlLaw m_law;
  DepthSource m_depth;
  SecondOrderIbvs m_ibvs;
  NormTask m_norm;
  AlignmentTask m_align;
  ActiveCost m_cost;
  ActivationCriterion m_criterion;
  SwitchingPhases m_phases;
  std::unique_ptr<Observer> m_observer;
  MotionLimits m_limits;
  OrbitExcitation m_orbit;
  TwistProjection m_projection;
  AlignmentTask::Secondary m_secondary; // the bounded excitation's terms beside the alignment
  // which null space gives way first in bound(): J_nu's (norm, alignment) or L's freed directions
  enum class NullSpace { None, Norm, Freed } m_nullSpace = NullSpace::None;
  Phase m_phase = Phase::Norm;
  vpColVector m_sStar, m_chiStar, m_chiTrue, m_s, m_sMeasured, m_sPredicted, m_e, m_eDot, m_chiLaw, m_uDot,
      m_command, m_xiFrame;
  // the step's storage, sized in the constructor and at the first measurement
  vpMatrix m_L, m_Ldot, m_P, m_mainRows;
  vpColVector m_chiDot, m_innovationRate, m_frameInnovationRate, m_r, m_alignAcc, m_uHistory, m_mainAcc,
      m_mainTwist, m_feasible;
  // the history of the last max_latency seconds, a ring of periods: time, twist, observer state
  std::vector<double> m_history;
  unsigned int m_historySlots = 0, m_historyCount = 0, m_historyHead = 0, m_historyStride = 0;
  // times relative to m_origin, the caller's time of the first period; m_clockResolution: of its readings
  double m_measurementPeriod = 0, m_time = 0, m_timeOffset = 0, m_lastMeasurement = 0, m_lastCorrection, m_lostTime;
  double m_origin = 0, m_clockResolution = 0, m_callersNow = 0;
  bool m_callersClock = false, m_measuredOnce = false, m_lost = false, m_diverged = false, m_active = false, m_seeding = false,
       m_projecting = false, m_wasActive = false;
  std::string m_message;
  unsigned int m_k = 0, m_boundedPeriods = 0, m_fallbacks = 0;
};
} // namespace visp_active
