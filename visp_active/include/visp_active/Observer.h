/*!
  \file Observer.h
  \brief Nonlinear observer of the inverse depths, eq. (2) of Spica et al.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class Observer
  \brief Active-SfM observer of eq. (2):

  \f[ \dot{\hat{\mathbf{s}}} = \mathbf{f}_m(\mathbf{s}, \boldsymbol\omega) + \boldsymbol\Omega^T \hat{\boldsymbol\chi}
      + \mathbf{H}\boldsymbol\xi, \qquad
      \dot{\hat{\boldsymbol\chi}} = \mathbf{f}_u(\mathbf{s}, \hat{\boldsymbol\chi}, \mathbf{u}) + \alpha \boldsymbol\Omega \boldsymbol\xi,
      \qquad \boldsymbol\xi = \mathbf{s} - \hat{\mathbf{s}} \f]

  The gain is chosen per point,
  \f$ \mathbf{H}_i = 2\sqrt{\alpha}\,\sigma_i \mathbf{n}\mathbf{n}^T + d(\mathbf{I} - \mathbf{n}\mathbf{n}^T) \f$ with
  \f$ \sigma_i = \|\boldsymbol\Omega_i\| \f$ and \f$ \mathbf{n} = \boldsymbol\Omega_i^T / \sigma_i \f$, so that the
  inverse-depth error \f$ z_i = \chi_i - \hat\chi_i \f$ obeys the critically damped
  \f$ \ddot z + 2\sqrt{\alpha\sigma_i^2}\,\dot z + \alpha\sigma_i^2 z = 0 \f$ (for slowly varying
  excitation); \f$ \mathbf{H}_i = d\,\mathbf{I} \f$ where \f$ \sigma_i \f$ vanishes and n is undefined.

  Use: computeDerivatives(s_k, u_k) at each control step, read the estimates, then integrate(dt)
  (explicit Euler), which keeps the paper-experiment integration scheme explicit.
*/
class Observer
{
public:
  /*! \param alpha estimation gain (> 0), \param d gain of the unexcited image direction (> 0). */
  Observer(double alpha, double d);

  /*! Sets \f$ \hat{\mathbf{s}}(0), \hat{\boldsymbol\chi}(0) \f$; chiHat0 must be positive (points in front). */
  void initialize(const vpColVector &sHat0, const vpColVector &chiHat0);

  /*!
    Evaluates eq. (2) at the measurement s and twist u; the results are read with the accessors.
    \param innovationWeight scales the innovation terms H xi and alpha Omega xi: 1 for a measurement
    at every step; with measurements every T seconds and predictions (s = s_hat, xi = 0) between,
    T / dt applies each measurement's correction once for the whole interval.
  */
  void computeDerivatives(const vpColVector &s, const vpColVector &u, double innovationWeight = 1.0);

  /*! Explicit Euler step of the estimates with the last derivatives. */
  void integrate(double dt);

  double alpha() const { return m_alpha; }
  double d() const { return m_d; }
  /*! Number of points N. */
  unsigned int pointCount() const { return m_chiHat.size(); }
  /*! \f$ \hat{\mathbf{s}} \f$ (2N). */
  const vpColVector &sHat() const { return m_sHat; }
  /*! \f$ \hat{\boldsymbol\chi} \f$ (N). */
  const vpColVector &chiHat() const { return m_chiHat; }
  /*! \f$ \boldsymbol\xi = \mathbf{s} - \hat{\mathbf{s}} \f$ at the last computeDerivatives (2N). */
  const vpColVector &xi() const { return m_xi; }
  /*! \f$ \sigma_i^2 \f$ at the last computeDerivatives (N). */
  const vpColVector &sigmaSquared() const { return m_sigma2; }
  /*! \f$ \dot{\hat{\mathbf{s}}} \f$ (2N). */
  const vpColVector &sHatDot() const { return m_sHatDot; }
  /*! \f$ \dot{\hat{\boldsymbol\chi}} \f$ (N), innovation included at innovationWeight: what integrate() applies. */
  const vpColVector &chiHatDot() const { return m_chiHatDot; }
  /*! \f$ \mathbf{f}_u(\mathbf{s}, \hat{\boldsymbol\chi}, \mathbf{u}) \f$: the model part of
      \f$ \dot{\hat{\boldsymbol\chi}} \f$, without the innovation. */
  const vpColVector &chiHatModelDot() const { return m_chiHatModelDot; }
  /*! \f$ \mathbf{f}_u + \alpha\boldsymbol\Omega^T\boldsymbol\xi \f$ (N): the rate of the estimate, the
      innovation at weight 1 whatever innovationWeight. ActiveServo takes its innovation part at each
      measurement and holds it until the next for L'.
      With innovationWeight w > 1, chiHatDot() adds the catch-up of a whole interval, (w - 1) times
      the innovation: a jump of chi_hat over one step, which the features do not follow. */
  const vpColVector &chiHatRate() const { return m_chiHatRate; }
  /*! The 2x2 gain \f$ \mathbf{H}_i \f$ of point i at the last computeDerivatives. */
  vpMatrix gain(unsigned int i) const;

private:
  void gainEntries(unsigned int i, double &h00, double &h01, double &h11) const;

  double m_alpha, m_d;
  vpColVector m_sHat, m_chiHat, m_xi, m_sigma2, m_sHatDot, m_chiHatDot, m_chiHatModelDot, m_chiHatRate;
  vpColVector m_omega; // Omega_i stacked (2N), at the last computeDerivatives
};
} // namespace visp_active
