/*!
  \file ActiveServo.h
  \brief The paper's whole controller: observer (2), laws (3) and (4), active term, switching,
  activation and the prediction between frames, for any ViSP loop to drive.
*/
#pragma once

#include <memory>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>

#include <visp_active/ActivationCriterion.h>
#include <visp_active/ActiveCost.h>
#include <visp_active/AlignmentTask.h>
#include <visp_active/NormTask.h>
#include <visp_active/Observer.h>
#include <visp_active/SecondOrderIbvs.h>
#include <visp_active/ServoSettings.h>
#include <visp_active/SwitchingPhases.h>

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

/*!
  \class ActiveServo
  \brief IBVS coupled with active structure from motion (Spica, Robuffo Giordano, Chaumette), in
  the manner of vpServo: it knows nothing of the robot or the camera, it takes features and the
  executed twist, and returns the next velocity command.

  At each control period k (period dt = ServoSettings::dt), with the twist \f$ \mathbf{u}_k \f$ the
  robot executes:
  - the features: a new measurement if one came in, otherwise the prediction
    \f$ \mathbf{s} \leftarrow \mathbf{s} + \mathbf{L}(\mathbf{s}, \boldsymbol\chi)\mathbf{u}\,dt \f$ from the last one;
  - the observer (2) (DepthSource::Observer) evaluates its derivatives; it runs on its model between
    measurements (\f$ \boldsymbol\xi = 0 \f$), and a measurement's innovation is applied once, weighted
    by the time since the previous one (at most one measurement period plus dt);
  - the law gives \f$ \dot{\mathbf{u}}_k \f$: eq. (3), or for ControlLaw::Active eq. (4) with
    \f$ \mathbf{r} = k\nabla\mathcal{V} \f$ while the ActivationCriterion is on, then the alignment phase
    and eq. (3) (SwitchingPhases);
  - the command is \f$ \mathbf{u}_{k+1} = \mathbf{u}_k + dt\,\dot{\mathbf{u}}_k \f$ (explicit Euler, as are
    the observer's estimates).

  Without a measurement for lostTimeout seconds the servo brakes, \f$ \dot{\mathbf{u}} = -b\,\mathbf{u} \f$, and
  targetLost() becomes true; it also brakes before the first measurement.

  \code
  visp_active::ActiveServo servo(desired, visp_active::ControlLaw::Active, visp_active::DepthSource::Observer);
  for (;;) {
    robot.getVelocity(vpRobot::CAMERA_FRAME, u);        // the twist actually executed
    if (newFrame) servo.update(features, stamp, u); else servo.update(u);
    robot.setVelocity(vpRobot::CAMERA_FRAME, servo.command());
  }
  \endcode
*/
class ActiveServo
{
public:
  /*!
    \param sStar desired features s* (2N, normalized, N >= 3),
    \param chiStar inverse depths at the desired pose (N): the constant of DepthSource::Constant;
    may be empty for the other sources.
    Throws std::invalid_argument naming the setting when one is out of range.
  */
  ActiveServo(const vpColVector &sStar, const vpColVector &chiStar, ControlLaw law, DepthSource depth,
              const ServoSettings &settings = ServoSettings());
  /*! From the desired features as ViSP's vpFeaturePoint (x, y, Z): s* and chi* = 1/Z. */
  ActiveServo(const std::vector<vpFeaturePoint> &desired, ControlLaw law, DepthSource depth,
              const ServoSettings &settings = ServoSettings());

  /*! Nominal time between measurements (s), 0 when one comes every period (the default): bounds
      the interval a measurement's innovation is weighted by. */
  void setMeasurementPeriod(double period);

  /*! chi given from outside (N): the depths of DepthSource::External, and the truth
      ActivationCriterion::Mode::Oracle compares the estimate with. Call before update(). */
  void setTrueDepths(const vpColVector &chi);

  /*! One control period with a new measurement s (2N) taken at time \p stamp (s, the servo's clock
      time()), and the executed twist u (6). Returns command(). */
  const vpColVector &update(const vpColVector &s, double stamp, const vpColVector &u);
  /*! The same with the features as vpFeaturePoint (their x, y). */
  const vpColVector &update(const std::vector<vpFeaturePoint> &s, double stamp, const vpColVector &u);
  /*! One control period without a measurement (between frames). Returns command(). */
  const vpColVector &update(const vpColVector &u);

  /*! Velocity command \f$ \mathbf{u}_{k+1} = \mathbf{u}_k + dt\,\dot{\mathbf{u}}_k \f$ for the coming period (6). */
  const vpColVector &command() const { return m_command; }
  /*! \f$ \dot{\mathbf{u}}_k \f$ of the last period (6). */
  const vpColVector &acceleration() const { return m_uDot; }
  /*! Time of the last period (s): k dt. */
  double time() const { return m_time; }
  /*! Periods done. */
  unsigned int periods() const { return m_k; }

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
  /*! The features the laws used in the last period, measured or predicted (2N; empty before the first measurement). */
  const vpColVector &features() const { return m_s; }
  /*! The last measurement (2N; empty before the first). */
  const vpColVector &lastMeasurement() const { return m_sMeasured; }
  /*! \f$ \mathbf{e} = \mathbf{s} - \mathbf{s}^* \f$ of the last period (2N). */
  const vpColVector &error() const { return m_e; }
  /*! \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$ of the last period (2N). */
  const vpColVector &errorRate() const { return m_eDot; }
  /*! The features expected at the next period, \f$ \mathbf{s} + \dot{\mathbf{e}}\,dt \f$ (2N; empty before
      the first measurement): what update(u) uses without a measurement, and where a tracker may look. */
  const vpColVector &predictedFeatures() const { return m_sPredicted; }
  /*! \f$ \nu = \|\mathbf{e}\| \f$ of the last period. */
  double nu() const { return m_e.frobeniusNorm(); }
  const vpColVector &desiredFeatures() const { return m_sStar; }

  /*! True once a measurement came in. */
  bool measured() const { return m_measuredOnce; }
  /*! True while braking: no measurement for lostTimeout, or none yet. */
  bool braking() const { return m_braking || !m_measuredOnce; }
  /*! True once no measurement came for lostTimeout (then for good). */
  bool targetLost() const { return m_braking; }
  /*! Time the target was declared lost (NaN if never). */
  double lostTime() const { return m_lostTime; }
  /*! Time stamp of the last measurement. */
  double lastMeasurementTime() const { return m_lastMeasurement; }
  /*! The switching phases (times of the switches, forced alignment). */
  const SwitchingPhases &switching() const { return m_phases; }
  /*! The observer (nullptr unless DepthSource::Observer). */
  const Observer *observer() const { return m_observer.get(); }

  ControlLaw law() const { return m_law; }
  DepthSource depthSource() const { return m_depth; }
  const ServoSettings &settings() const { return m_settings; }

private:
  const vpColVector &period(const vpColVector *s, double stamp, const vpColVector &u);
  void lawAcceleration(const vpColVector &u, bool fresh); // into m_uDot; fresh: a measurement came in
  void addSeed(const vpColVector &u, vpColVector &r);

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
  vpColVector m_sStar, m_chiStar, m_chiTrue, m_s, m_sMeasured, m_sPredicted, m_e, m_eDot, m_chiLaw, m_uDot,
      m_command;
  // the step's storage, sized in the constructor and at the first measurement
  vpMatrix m_L, m_Ldot, m_P;
  vpColVector m_chiDot, m_innovationRate, m_r, m_alignAcc;
  double m_measurementPeriod = 0, m_time = 0, m_lastMeasurement = 0, m_lastCorrection, m_lostTime;
  bool m_measuredOnce = false, m_braking = false, m_active = false, m_seeding = false;
  unsigned int m_k = 0;
};
} // namespace visp_active
