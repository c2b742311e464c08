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
  \brief Decides at each step whether the active term is on: only while the 3-D estimate is
  not accurate enough.

  - Mode::Excitation (default, measurable): from the observer's own excitation. Under eq. (2) the
    error of point i decays like the critically damped \f$ (1 + \Phi_i)e^{-\Phi_i} \f$ with the
    accumulated rate \f$ \Phi_i(t) = \int_0^t \sqrt{\alpha}\,\sigma_i\,d\tau \f$. The indicator is
    the worst predicted residual \f$ \max_i (1 + \Phi_i)e^{-\Phi_i} \f$ (fraction of the initial
    error left) and the term is on while it exceeds the threshold (default 0.01). Since
    \f$ \Phi_i \f$ only grows, once off it stays off.
  - Mode::Oracle (simulation studies): from the truth, indicator
    \f$ \|\boldsymbol\chi - \hat{\boldsymbol\chi}\| / \|\boldsymbol\chi\| \f$, on while it exceeds the threshold
    (default 0.01); it switches back on if the error grows again.
  - Mode::Always: always on (the indicator is 1), for ablations.

  The decision at a step uses what was accumulated before it; update() then adds that step's excitation.
*/
class ActivationCriterion
{
public:
  enum class Mode { Excitation, Oracle, Always };

  /*! \param alpha the observer's gain (sets the rate), \param threshold in (0, 1). */
  ActivationCriterion(Mode mode, double threshold, double alpha);

  /*!
    Decision for this step.
    \param sigma2 per-point \f$ \sigma_i^2 \f$ (Observer::sigmaSquared()), \param dt the step,
    \param chi true inverse depths and \param chiHat estimates (Mode::Oracle only; ignored otherwise).
  */
  bool update(const vpColVector &sigma2, double dt, const vpColVector &chi = vpColVector(),
              const vpColVector &chiHat = vpColVector());

  /*! Last decision. */
  bool active() const { return m_active; }
  /*! The quantity compared to the threshold at the last update. */
  double indicator() const { return m_indicator; }
  Mode mode() const { return m_mode; }
  double threshold() const { return m_threshold; }

  /*! "excitation", "oracle" or "always". */
  static std::string modeName(Mode mode);
  /*! Inverse of modeName; throws std::invalid_argument listing the valid names. */
  static Mode modeFromName(const std::string &name);

private:
  Mode m_mode;
  double m_threshold, m_sqrtAlpha;
  vpColVector m_phi;
  bool m_active = true;
  double m_indicator = 1;
};
} // namespace visp_active
