/*!
  \file ActivationCriterion.h
  \brief Adaptive activation of the active-SfM optimisation (paper Sect. I and III).
*/
#pragma once

#include <string>

#include <visp3/core/vpColVector.h>

namespace visp_active
{
/*!
  \class ActivationCriterion
  \brief Decides at each step whether the active term is on: on while the 3-D estimate is poor,
  off once it is good, and on again when it becomes poor again (the paper: "enable the SfM
  optimization only when strictly needed such as, e.g., when the 3-D estimation error grows larger
  than some desired minimum threshold"). Separate on and off thresholds give it hysteresis.

  - Mode::Excitation (default, measurable: only the observer's own signals). The indicator is the
    fraction of the depth error the observer predicts is left since the estimate was last found
    poor, \f$ R = \max_i |\tilde z_i| \f$ (Observer::predictedError(): its linearised error dynamics
    run with its own gains and corrections). It sees what the observer sees: under a constant
    excitation it is the critically damped \f$ (1 + \Phi_i)e^{-\Phi_i} \f$,
    \f$ \Phi_i = \int \sqrt{\alpha}\,\sigma_i\,d\tau \f$, but an excitation whose direction turns faster
    than the gains act leaves most of the error, and so most of R, where \f$ \Phi \f$ alone would
    declare the estimate good. The term turns off when R falls below thresholdOff (ServoSettings::thresholdOff).
    Off, it watches the innovation: in the excited regime \f$ \boldsymbol\xi_i \f$ settles to
    \f$ z_i/\sqrt{\alpha} \f$ along \f$ \boldsymbol\Omega_i \f$, and a feature that the model did not predict
    (a target that moved) shows at once, so \f$ \hat\epsilon = \sqrt{\alpha}\max_i\|\boldsymbol\xi_i\|/\hat\chi_i \f$
    estimates the relative depth error. When \f$ \hat\epsilon \f$ exceeds thresholdOn (ServoSettings::thresholdOn) the
    estimate is poor again: the term turns on and restarted() asks the caller to restart the
    predicted error from 1 (Observer::resetPredictedError).
  - Mode::Oracle (simulation studies): from the truth, \f$ \|\boldsymbol\chi - \hat{\boldsymbol\chi}\| / \|\boldsymbol\chi\| \f$:
    off below thresholdOff, on again above thresholdOn.
  - Mode::Always: always on (the indicator is 1), for ablations.

  It starts on.
*/
class ActivationCriterion
{
public:
  /*! What the decision is based on: the observer's own signals, the truth, or nothing (see the class
      description). */
  enum class Mode { Excitation, Oracle, Always };

  /*! \param mode what the decision is based on, \param thresholdOn the error estimate above which
      the term turns on again, \param thresholdOff the indicator below which it turns off,
      \param alpha the observer's gain (scales the innovation's error estimate); 0 < thresholdOff <=
      thresholdOn < 1. */
  ActivationCriterion(Mode mode, double thresholdOn, double thresholdOff, double alpha);

  /*!
    Decision for this step.
    \param predictedError the fraction of the error left per point (Observer::predictedError(), N;
    Mode::Excitation), \param xi the innovation \f$ \boldsymbol\xi \f$ (Observer::xi(), 2N),
    \param chiHat the estimates (N), \param chi true inverse depths (Mode::Oracle only; ignored
    otherwise).
  */
  bool update(const vpColVector &predictedError, const vpColVector &xi, const vpColVector &chiHat,
              const vpColVector &chi = vpColVector());
  /*! True when the last update() found the estimate poor again (Mode::Excitation): the caller
      restarts the observer's predicted error. */
  bool restarted() const { return m_restarted; }

  /*! Last decision. */
  bool active() const { return m_active; }
  /*! The quantity compared to the off threshold at the last update: R (Excitation; 1 when it
      restarted), the relative error (Oracle), 1 (Always). */
  double indicator() const { return m_indicator; }
  /*! Excitation: the innovation's estimate of the relative depth error \f$ \hat\epsilon \f$ at the
      last update, compared to the on threshold; the relative error itself for Oracle. */
  double errorEstimate() const { return m_errorEstimate; }
  /*! Times the term was turned on again after being off. */
  unsigned int reactivations() const { return m_reactivations; }
  /*! What the decision is based on. */
  Mode mode() const { return m_mode; }
  /*! The error estimate above which the term turns on again (ServoSettings::thresholdOn). */
  double thresholdOn() const { return m_on; }
  /*! The indicator below which the term turns off (ServoSettings::thresholdOff). */
  double thresholdOff() const { return m_off; }

  /*! "excitation", "oracle" or "always". */
  static std::string modeName(Mode mode);
  /*! Inverse of modeName; throws std::invalid_argument listing the valid names. */
  static Mode modeFromName(const std::string &name);

private:
  Mode m_mode;
  double m_on, m_off, m_sqrtAlpha;
  bool m_active = true, m_restarted = false;
  double m_indicator = 1, m_errorEstimate = 0;
  unsigned int m_reactivations = 0;
};
} // namespace visp_active
