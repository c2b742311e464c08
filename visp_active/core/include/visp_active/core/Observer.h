/*!
  \file Observer.h
  \brief Nonlinear observer of the inverse depths, eq. (2) of Spica et al., at any measurement rate.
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

  **Three ways to use it at a step**, then integrate(dt) (explicit Euler, the project's scheme):
  - computeDerivatives(s, u): a measurement at every step, eq. (2) as written;
  - predict(u): no measurement at this step, eq. (2) with \f$ \mathbf{s} = \hat{\mathbf{s}} \f$
    (\f$ \boldsymbol\xi = 0 \f$): the model runs on between measurements;
  - correct(s, u, T): a measurement closing an interval T since the previous one (a camera slower
    than the loop). Its innovation is applied at once as the exact discrete-time correction of the
    interval, then the model runs on as predict() does.

  **The discrete correction.** Between measurements \f$ \hat{\mathbf{s}} \f$ follows the model with
  \f$ \hat\chi \f$, so along n the error grows by \f$ \sigma T z \f$ over the interval. Applying (2)'s
  innovation in one Euler step of length T (\f$ \hat{\mathbf{s}} \mathrel{+}= T\mathbf{H}\boldsymbol\xi \f$,
  \f$ \hat\chi \mathrel{+}= T\alpha\boldsymbol\Omega\boldsymbol\xi \f$) gives, with
  \f$ \kappa = \sqrt\alpha\,\sigma_i T \f$ and \f$ x = \sqrt\alpha\,\xi_n \f$, the map over one interval
  \f[ \begin{pmatrix} x \\ z \end{pmatrix}_{k+1} = \begin{pmatrix} 1 - 2\kappa - \kappa^2 & \kappa \\ -\kappa & 1 \end{pmatrix}
      \begin{pmatrix} x \\ z \end{pmatrix}_k \f]
  of trace \f$ 2 - 2\kappa - \kappa^2 \f$ and determinant \f$ 1 - 2\kappa \f$: by Jury's test it is stable
  only for \f$ \kappa < 2\sqrt2 - 2 = 0.83 \f$ (spectral radius 1.6 at \f$ \kappa = 1 \f$), which a 30 Hz
  camera crosses at \f$ \sigma_i \f$ = 1.1 /s. With a correction
  \f$ \xi_n \leftarrow (1 - g)\,\xi_n \f$, \f$ \hat\chi \leftarrow \hat\chi + c\,\xi_n \f$ the map is
  \f$ \begin{pmatrix} 1 - g - \sigma T c & \sigma T \\ -c & 1 \end{pmatrix} \f$ (in \f$ \xi_n, z \f$), of
  determinant \f$ 1 - g \f$ and trace \f$ 2 - g - \sigma T c \f$. Its poles are the continuous design's
  double pole \f$ p = e^{-\kappa} \f$ over the interval for
  \f[ g = 1 - e^{-2\kappa}, \qquad c = \frac{(1 - p)^2}{\sigma T}, \text{ i.e. }
      \hat\chi \mathrel{+}= T\alpha_{\mathrm{eff}}\boldsymbol\Omega\boldsymbol\xi,\;
      \alpha_{\mathrm{eff}} = \alpha\Big(\frac{1 - e^{-\kappa}}{\kappa}\Big)^2, \f]
  and across n \f$ g_\perp = 1 - e^{-dT} \f$: stable for every \f$ \kappa \f$, and equal to the Euler
  step to first order in \f$ \kappa \f$.

  **The predicted error.** Alongside the estimates the observer runs the linearisation of its own
  error dynamics, \f$ \dot{\tilde\xi} = \boldsymbol\Omega^T\tilde z - \mathbf{H}\tilde\xi \f$,
  \f$ \dot{\tilde z} = a\,\tilde z - \alpha\boldsymbol\Omega\tilde\xi \f$ with
  \f$ a = \partial f_u/\partial\chi = 2 v_z\hat\chi + y\omega_x - x\omega_y \f$, from
  \f$ (\tilde\xi, \tilde z) = (0, 1) \f$ at resetPredictedError(), with the same gains, corrections
  and integration as the estimates. predictedError() is then the fraction of an error present at
  the reset that is left now, whatever the excitation did: where a constant excitation gives the
  critically damped \f$ (1 + \Phi)e^{-\Phi} \f$, \f$ \Phi = \int\sqrt\alpha\,\sigma\,dt \f$, an excitation whose
  direction n turns faster than the gains (the swirl of an active motion) leaves most of it.
*/
class Observer
{
public:
  /*! \param alpha estimation gain (> 0), \param d gain of the unexcited image direction (> 0). */
  Observer(double alpha, double d);

  /*! Sets \f$ \hat{\mathbf{s}}(0), \hat{\boldsymbol\chi}(0) \f$ (chiHat0 positive: points in front) and
      resets the predicted error. */
  void initialize(const vpColVector &sHat0, const vpColVector &chiHat0);

  /*! A measurement s at this step: eq. (2) at (s, u); integrate() applies it with explicit Euler. */
  void computeDerivatives(const vpColVector &s, const vpColVector &u);
  /*! No measurement at this step: eq. (2) at \f$ \mathbf{s} = \hat{\mathbf{s}} \f$, the model alone. */
  void predict(const vpColVector &u);
  /*!
    A measurement s closing an interval of \p interval seconds (> 0) since the previous
    correction: the discrete correction of the class description, applied to the estimates now,
    then eq. (2)'s model at (s, u) with the corrected estimates. xi() is the innovation before the
    correction, chiHatDot() spreads the correction over the interval.
  */
  void correct(const vpColVector &s, const vpColVector &u, double interval);

  /*! Explicit Euler step of the estimates and of the predicted error with the last derivatives. */
  void integrate(double dt);

  /*! Restarts the predicted error from 1 at every point (the estimate is found poor again). */
  void resetPredictedError();

  /*! Doubles copyState() writes (12N): the estimates, the predicted error, and the derivatives
      integrate() applies to them. */
  unsigned int stateSize() const { return 12 * pointCount(); }
  /*! Writes the state to \p dst (stateSize() doubles): what integrate() goes on from. ActiveServo
      keeps a history of them to correct a late measurement at its stamp. */
  void copyState(double *dst) const;
  /*! Restores a state copyState() wrote for the same number of points. */
  void setState(const double *src);

  /*! Estimation gain \f$ \alpha \f$ of (2). */
  double alpha() const { return m_alpha; }
  /*! Gain d of the image direction the motion does not excite (\f$ \mathbf{H}_i \f$ across n). */
  double d() const { return m_d; }
  /*! Number of points N. */
  unsigned int pointCount() const { return m_chiHat.size(); }
  /*! \f$ \hat{\mathbf{s}} \f$ (2N). */
  const vpColVector &sHat() const { return m_sHat; }
  /*! \f$ \hat{\boldsymbol\chi} \f$ (N). */
  const vpColVector &chiHat() const { return m_chiHat; }
  /*! \f$ \boldsymbol\xi = \mathbf{s} - \hat{\mathbf{s}} \f$ at the last step (2N): 0 after predict(),
      before the correction after correct(). */
  const vpColVector &xi() const { return m_xi; }
  /*! \f$ \sigma_i^2 \f$ at the last step (N). */
  const vpColVector &sigmaSquared() const { return m_sigma2; }
  /*! \f$ \dot{\hat{\mathbf{s}}} \f$ (2N) that integrate() applies. */
  const vpColVector &sHatDot() const { return m_sHatDot; }
  /*! The rate of \f$ \hat{\boldsymbol\chi} \f$ (N): \f$ \mathbf{f}_u + \alpha\boldsymbol\Omega\boldsymbol\xi \f$,
      after correct() \f$ \mathbf{f}_u \f$ plus the correction divided by its interval. */
  const vpColVector &chiHatDot() const { return m_chiHatDot; }
  /*! \f$ \mathbf{f}_u(\mathbf{s}, \hat{\boldsymbol\chi}, \mathbf{u}) \f$: the model part of chiHatDot(). */
  const vpColVector &chiHatModelDot() const { return m_chiHatModelDot; }
  /*! \f$ |\tilde z_i| \f$ (N): the fraction of the error at resetPredictedError() left now, by the
      linearised error dynamics. */
  const vpColVector &predictedError() const { return m_predicted; }
  /*! The 2x2 gain \f$ \mathbf{H}_i \f$ of point i at the last step (the continuous design). */
  vpMatrix gain(unsigned int i) const;

private:
  enum class Step { Measured, Predicted, Corrected };
  void gainEntries(unsigned int i, double &h00, double &h01, double &h11) const;
  void evaluate(const vpColVector &s, const vpColVector &u, Step step, double interval);

  double m_alpha, m_d;
  vpColVector m_sHat, m_chiHat, m_xi, m_sigma2, m_sHatDot, m_chiHatDot, m_chiHatModelDot;
  vpColVector m_omega; // Omega_i stacked (2N), at the last step
  vpColVector m_chiHatStep; // what integrate() applies to chi_hat per second (N)
  // the predicted error: xi~ (2N), z~ (N) and their derivatives
  vpColVector m_pxi, m_pz, m_pxiDot, m_pzDot, m_predicted;
};
} // namespace visp_active
