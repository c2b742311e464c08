/*!
  \file CaseSimulation.h
  \brief One of the paper's four experimental cases (Sect. IV), simulated with exact projection.
*/
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <visp_active/ActivationCriterion.h>
#include <visp_active/ActiveCost.h>
#include <visp_active/AlignmentTask.h>
#include <visp_active/FeatureSensor.h>
#include <visp_active/NormTask.h>
#include <visp_active/Observer.h>
#include <visp_active/Scenario.h>
#include <visp_active/SecondOrderIbvs.h>
#include <visp_active/SwitchingPhases.h>

namespace visp_active
{
/*! The paper's cases; the values are the paper's numbering. */
enum class Case {
  Active = 1,   //!< law (4) + active term + switching to (3), observer on (blue)
  Observer = 2, //!< law (3), observer on, no optimisation (red)
  Constant = 3, //!< law (3), chi_hat = chi* at the desired pose, observer off (green)
  Truth = 4     //!< law (3), chi_hat = chi, the ground truth (black)
};

/*! "active", "observer", "constant" or "truth". */
std::string caseName(Case c);

/*!
  \struct CaseLog
  \brief Time histories of a run, one sample per control step k = 0..K (K = duration / dt), row-major.
*/
struct CaseLog {
  unsigned int pointCount = 0;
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
  std::string status;            //!< "running", "completed", "point_behind_camera", "target_lost" or "diverged"
  std::string message;           //!< detail when status is not "completed"
  double tSwitch;                //!< time law (4) was left (NaN outside case 1 or if never)
  double tClassical;             //!< time law (3) took over in case 1 (NaN otherwise)
  bool alignmentForced = false;  //!< true when the nu_f safeguard ended the alignment phase
  double tLost;                  //!< time the target was declared lost (NaN if never)

  /*! Number of samples. */
  size_t size() const { return t.size(); }
};

/*!
  \class CaseSimulation
  \brief Closed loop of one case with the fixed integration scheme:

  at step k, measure s_k at pose k; compute u'_k and the observer's derivatives with u_k; move the
  camera by u_k for dt (cMo <- exp(u_k dt)^-1 cMo, vpExponentialMap, as vpSimulatorCamera does in
  the camera frame, without its velocity saturation); then u_{k+1} = u_k + dt u'_k and explicit
  Euler for s_hat and chi_hat.

  The sensor decides when a measurement comes in: every step for GeometricSensor (exact
  projection), at the camera rate for ImageSensor. Between measurements the law uses the
  prediction s' = L(s, chi_law) u integrated from the last measurement, chi_law being the chi the
  law uses: in cases 1 and 2 this is the observer's model with its estimate chi_hat, anchored at
  the measurement. (The observer's own state s_hat is not used: it carries the innovation offset
  xi, which at rest decays only at the rate d, so the law would bring s_hat, not s, to s*: with
  exact 60 Hz measurements case 2 then ends at nu/nu0 = 1.6e-2.) The observer itself runs on its
  model between measurements (xi = 0). When a
  measurement arrives the observer's innovation is applied once, weighted by the time since the
  previous one (at most a frame interval), so no measurement is used twice. Without a measurement
  for tracking.lost_timeout the camera is braked, u' = -brake_rate u, and the run ends
  "target_lost". It also ends early if a point goes behind the camera or a value stops being finite.
*/
class CaseSimulation
{
public:
  /*! Validates the scenario (std::invalid_argument) and sets the initial state; without a sensor,
      the features are the exact projection at every step (geometric mode). */
  CaseSimulation(const Scenario &scenario, Case c, std::shared_ptr<FeatureSensor> sensor = nullptr);

  /*! Advances one control step; returns false once the run has ended. */
  bool step();
  /*! Runs to the end and returns the log. */
  const CaseLog &run();

  const CaseLog &log() const { return m_log; }
  const Scenario &scenario() const { return m_scenario; }
  Case caseId() const { return m_case; }
  /*! Desired features s* (2N). */
  const vpColVector &desiredFeatures() const { return m_sStar; }
  /*! Current camera pose. */
  const vpHomogeneousMatrix &pose() const { return m_cMo; }
  /*! Current twist u_k. */
  const vpColVector &twist() const { return m_u; }
  /*! Control steps K = round(duration / dt); the log holds K + 1 samples. */
  unsigned int stepCount() const { return m_steps; }
  /*! The feature source. */
  const std::shared_ptr<FeatureSensor> &sensor() const { return m_sensor; }

private:
  void finish(const std::string &status, const std::string &message);
  vpColVector acceleration(const vpColVector &e, const vpColVector &chiLaw, bool &active);

  Scenario m_scenario;
  Case m_case;
  SecondOrderIbvs m_ibvs;
  NormTask m_norm;
  AlignmentTask m_align;
  ActiveCost m_cost;
  ActivationCriterion m_criterion;
  SwitchingPhases m_phases;
  std::unique_ptr<Observer> m_observer; // cases 1 and 2 only
  std::shared_ptr<FeatureSensor> m_sensor;
  vpHomogeneousMatrix m_cMo;
  vpColVector m_sStar, m_chiStar, m_s, m_sTrue, m_sMeasured, m_sPredicted, m_chi, m_u, m_eDot;
  bool m_measuredOnce = false, m_braking = false;
  double m_lastMeasurement = 0, m_lastCorrection;
  unsigned int m_k = 0, m_steps;
  CaseLog m_log;
};
} // namespace visp_active
