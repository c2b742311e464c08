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

  - Mode::Excitation (default, measurable: only the observer's own signals). Under eq. (2) the
    error of point i decays like the critically damped \f$ (1 + \Phi_i)e^{-\Phi_i} \f$ with the
    accumulated rate \f$ \Phi_i(t) = \int \sqrt{\alpha}\,\sigma_i\,d\tau \f$ since the estimate was last
    found poor. The indicator is that predicted fraction left, \f$ R = \max_i (1 + \Phi_i)e^{-\Phi_i} \f$;
    the term turns off when R falls below thresholdOff (default 0.01: 1 % left).
    Off, it watches the innovation: in the excited regime \f$ \boldsymbol\xi_i \f$ settles to
    \f$ z_i/\sqrt{\alpha} \f$ along \f$ \boldsymbol\Omega_i \f$, and a feature that the model did not predict
    (a target that moved) shows at once, so \f$ \hat\epsilon = \sqrt{\alpha}\max_i\|\boldsymbol\xi_i\|/\hat\chi_i \f$
    estimates the relative depth error. When \f$ \hat\epsilon \f$ exceeds thresholdOn (default 0.1) the
    estimate is poor again: the term turns on and \f$ \Phi \f$ restarts from 0.
  - Mode::Oracle (simulation studies): from the truth, \f$ \|\boldsymbol\chi - \hat{\boldsymbol\chi}\| / \|\boldsymbol\chi\| \f$:
    off below thresholdOff, on again above thresholdOn.
  - Mode::Always: always on (the indicator is 1), for ablations.

  It starts on. The decision at a step uses what was accumulated before it; update() then adds
  that step's excitation.
*/
class ActivationCriterion
{
public:
  enum class Mode { Excitation, Oracle, Always };

  /*! \param alpha the observer's gain (sets the rate); 0 < thresholdOff <= thresholdOn < 1. */
  ActivationCriterion(Mode mode, double thresholdOn, double thresholdOff, double alpha);

  /*!
    Decision for this step.
    \param sigma2 per-point \f$ \sigma_i^2 \f$ (Observer::sigmaSquared()), \param xi the innovation
    \f$ \boldsymbol\xi \f$ (Observer::xi(), 2N), \param chiHat the estimates (N), \param dt the step,
    \param chi true inverse depths (Mode::Oracle only; ignored otherwise).
  */
  bool update(const vpColVector &sigma2, const vpColVector &xi, const vpColVector &chiHat, double dt,
              const vpColVector &chi = vpColVector());

  /*! Last decision. */
  bool active() const { return m_active; }
  /*! The quantity compared to the off threshold at the last update: R (Excitation), the relative
      error (Oracle), 1 (Always). */
  double indicator() const { return m_indicator; }
  /*! Excitation: the innovation's estimate of the relative depth error \f$ \hat\epsilon \f$ at the
      last update, compared to the on threshold; the relative error itself for Oracle. */
  double errorEstimate() const { return m_errorEstimate; }
  /*! Times the term was turned on again after being off. */
  unsigned int reactivations() const { return m_reactivations; }
  Mode mode() const { return m_mode; }
  double thresholdOn() const { return m_on; }
  double thresholdOff() const { return m_off; }

  /*! "excitation", "oracle" or "always". */
  static std::string modeName(Mode mode);
  /*! Inverse of modeName; throws std::invalid_argument listing the valid names. */
  static Mode modeFromName(const std::string &name);

private:
  Mode m_mode;
  double m_on, m_off, m_sqrtAlpha;
  vpColVector m_phi;
  bool m_active = true;
  double m_indicator = 1, m_errorEstimate = 0;
  unsigned int m_reactivations = 0;
};
} // namespace visp_active
