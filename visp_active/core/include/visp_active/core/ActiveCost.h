/*!
  \file ActiveCost.h
  \brief The active-SfM cost V(u) whose gradient is spent in the null space of the norm task.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class ActiveCost
  \brief \f$ \mathcal{V}(\mathbf{u}) = k_\sigma\gamma\log\frac{\gamma + \sigma^2}{\gamma} - \frac{k_d}{2}\|\mathbf{u}\|^2 \f$
  (and the swirl penalty \f$ -\frac{k_e}{2}\|\mathbf{e}_\perp\|^2/\nu^2 \f$ of addSwirlPenalty(), ours),
  \f$ \sigma^2 = \frac1N\sum_i\sigma_i^2 \f$ (paper Sect. IV), and the secondary term
  \f$ \mathbf{r} = k\nabla_\mathbf{u}\mathcal{V} \f$ of eq. (4).

  The log saturates the reward for excitation; the penalty covers the whole twist u, not only v:
  at acceleration level a velocity left in the null space is otherwise never damped and the
  camera drifts. When the optimisation is switched off r keeps only that damping, \f$ -k k_d \mathbf{u} \f$.
*/
class ActiveCost
{
public:
  /*! All gains must be positive: k (gradient step), kSigma, gamma, kD; kE >= 0 (the swirl penalty). */
  ActiveCost(double k, double kSigma, double gamma, double kD, double kE = 0);

  /*! \f$ \mathcal{V}(\mathbf{u}) \f$ at features s. */
  double value(const vpColVector &s, const vpColVector &u) const;
  /*! \f$ \nabla_\mathbf{u}\mathcal{V} = \frac{k_\sigma\gamma}{\gamma + \sigma^2}\nabla_\mathbf{u}\sigma^2 - k_d\mathbf{u} \f$ (6). */
  vpColVector gradient(const vpColVector &s, const vpColVector &u) const;
  /*! The same into \p out (6), without allocating. */
  void gradient(const vpColVector &s, const vpColVector &u, vpColVector &out) const;
  /*! \f$ \mathbf{r} = k\nabla_\mathbf{u}\mathcal{V} \f$ when \p active, else \f$ -k k_d \mathbf{u} \f$ (6). */
  vpColVector term(const vpColVector &s, const vpColVector &u, bool active) const;
  /*! The same into \p out (6), without allocating. */
  void term(const vpColVector &s, const vpColVector &u, bool active, vpColVector &out) const;

  /*! How well the ascent is going: \f$ \|\mathbf{P}\nabla\mathcal{V}_\sigma\| / (k_\sigma\|\mathbf{v}\|) \f$, about 2 for a
      lateral motion, near 0 where the gradient ascent is stuck on its symmetric equilibrium (a pure
      rotation about the optical axis, an approach along it); infinite while the camera is still
      starting from rest (|v| < 0.01 m/s). \param s the features (2N), \param u the twist (6),
      \param P the projector of the norm task (6x6). */
  double ascentRatio(const vpColVector &s, const vpColVector &u, const vpMatrix &P) const;
  /*! The unit direction of the null space along which \f$ \sigma^2 \f$ grows fastest: the top
      eigenvector of \f$ \mathbf{P}\,\mathrm{diag}(\mathbf{Q}, \mathbf{0})\,\mathbf{P} \f$ (\f$ \sigma^2 = \mathbf{v}^T\mathbf{Q}\mathbf{v} \f$)
      nearest the current twist (by symmetry that eigenspace is a plane where the seed is needed,
      so the pick must not jump from step to step); at rest, a fixed orientation. */
  vpColVector seedDirection(const vpColVector &s, const vpColVector &u, const vpMatrix &P) const;

  /*!
    The swirl penalty's term of r while the optimisation is on: \f$ k\nabla_\mathbf{u} \f$ of
    \f$ -\frac{k_e}{2}\|\mathbf{e}_\perp\|^2/\nu^2 \f$, \f$ \mathbf{e}_\perp = \boldsymbol\Pi\mathbf{L}\mathbf{u} \f$,
    \f$ \boldsymbol\Pi = \mathbf{I} - \mathbf{e}\mathbf{e}^T/\nu^2 \f$, that is
    \f$ -k\,k_e\,\mathbf{L}^T\mathbf{e}_\perp/\nu^2 \f$, added to \p r (6).

    Why: in the null space of \f$ \mathbf{J}_\nu \f$ the ascent of \f$ \sigma^2 \f$ moves the camera
    sideways, which turns e about s* at \f$ w = \|\mathbf{e}_\perp\|/\nu \f$; the null space turns with e,
    so the direction of the excitation \f$ \boldsymbol\Omega_i \f$ spins (15 to 30 rad/s measured), faster
    than the observer's gains act, and the depth error stalls however large \f$ \sigma^2 \f$ is (see
    Observer, predicted error). The penalty \f$ k_e w^2/2 \f$ makes the ascent prefer the motions that
    excite without moving the features, the orbit about the target (L's near-null direction).
    \p eDot is \f$ \mathbf{L}\mathbf{u} \f$.
  */
  void addSwirlPenalty(const vpColVector &e, const vpColVector &eDot, const vpMatrix &L, vpColVector &r) const;

  /*! Gradient step k of \f$ \mathbf{r} = k\nabla_\mathbf{u}\mathcal{V} \f$. */
  double k() const { return m_k; }
  /*! Weight \f$ k_\sigma \f$ of the excitation reward. */
  double kSigma() const { return m_kSigma; }
  /*! Saturation \f$ \gamma \f$ of the log reward. */
  double gamma() const { return m_gamma; }
  /*! Damping \f$ k_d \f$ of the whole twist. */
  double kD() const { return m_kD; }
  /*! Weight \f$ k_e \f$ of the swirl penalty (0: none). */
  double kE() const { return m_kE; }

private:
  // kSigma gamma / (gamma + sigma^2) grad(sigma^2) into grad (6); returns sigma^2
  double excitationGradient(const vpColVector &s, const vpColVector &u, double *grad) const;

  double m_k, m_kSigma, m_gamma, m_kD, m_kE;
};
} // namespace visp_active
