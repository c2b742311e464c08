/*!
  \file AlignmentTask.h
  \brief Intermediate phase between the norm law (4) and the classical law (3): align e' with e.
*/
#pragma once

#include <visp_active/core/NormTask.h>

namespace visp_active
{
/*!
  \class AlignmentTask
  \brief Drives \f$ \mathbf{e}_\perp = \dot{\mathbf{e}} - \frac{\mathbf{e}^T\dot{\mathbf{e}}}{\nu^2}\mathbf{e} \f$ to zero
  inside the null space of \f$ \mathbf{J}_\nu \f$ while \f$ \nu \f$ keeps the second-order dynamics of (4).

  With \f$ \boldsymbol\Pi = \mathbf{I} - \mathbf{e}\mathbf{e}^T/\nu^2 \f$, \f$ \mathbf{e}_\perp = \boldsymbol\Pi\dot{\mathbf{e}} \f$ and
  \f$ \ddot{\mathbf{e}} = \mathbf{L}\dot{\mathbf{u}} + \dot{\mathbf{L}}\mathbf{u} \f$, the law
  \f[ \dot{\mathbf{u}} = \mathbf{a} + (\mathbf{L}\mathbf{P})^\dagger\big(-k_a\mathbf{e}_\perp - \dot{\boldsymbol\Pi}\dot{\mathbf{e}}
      - \boldsymbol\Pi(\mathbf{L}\mathbf{a} + \dot{\mathbf{L}}\mathbf{u})\big) \f]
  (a the main part of (4), P its projector) gives \f$ \dot{\mathbf{e}}_\perp = -k_a\mathbf{e}_\perp \f$ in the
  least-squares sense; since \f$ (\mathbf{L}\mathbf{P})^\dagger \f$ maps into the range of P,
  \f$ \mathbf{J}_\nu\dot{\mathbf{u}} = \mathbf{J}_\nu\mathbf{a} \f$ and nu's dynamics are untouched. Once e and e'
  are parallel, the classical law (3) continues the same straight-line decrease of e, so nu
  decreases monotonically across the switch (Spica et al., ICRA 2014).
*/
class AlignmentTask
{
public:
  /*! \param kAlign rate k_a (> 0, 1/s) at which e_perp decays. */
  explicit AlignmentTask(double kAlign);

  /*! \f$ \mathbf{e}_\perp = \dot{\mathbf{e}} - (\mathbf{e}^T\dot{\mathbf{e}}/\nu^2)\,\mathbf{e} \f$ (2N). */
  static vpColVector perpendicularError(const vpColVector &e, const vpColVector &eDot);
  /*! \f$ \|\mathbf{e}_\perp\| \f$, without forming e_perp. */
  static double perpendicularErrorNorm(const vpColVector &e, const vpColVector &eDot);

  /*! Camera acceleration of the alignment phase; \p task must have been updated at (e, L, Ldot, u). */
  vpColVector acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                           const vpColVector &u) const;
  /*! The same into \p out (6), without allocating: \f$ (\mathbf{L}\mathbf{P})^\dagger \f$ comes from a 5x5
      Cholesky on an orthonormal basis of P's range while L P is well conditioned there, from
      ViSP's SVD (vpMatrix::pseudoInverse) when it is not. */
  void acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                    const vpColVector &u, vpColVector &out) const;

  /*! Secondary terms of the null-space acceleration \f$ \mathbf{n} \f$, beside the alignment: the bounded
      excitation's orbit (ours). */
  struct Secondary {
    double lateral[2] = {0, 0}; //!< \f$ \mathbf{a}_{lat} \f$: the lateral acceleration \f$ (n_x, n_y) \f$ asked (m/s^2)
    double lateralWeight = 0;   //!< \f$ w_o \geq 0 \f$
    vpColVector damped;         //!< \f$ \mathbf{a}_d \f$ (6): the acceleration that damps the null-space twist
    double dampingWeight = 0;   //!< \f$ w_d > 0 \f$
  };
  /*!
    The alignment with the secondary terms in the same null space: the null-space acceleration
    \f$ \mathbf{n} = \mathbf{P}\dot{\mathbf{u}} \f$ minimises
    \f[ \|\mathbf{L}\mathbf{n} - \mathbf{t}\|^2 + w_o\|(n_x, n_y) - \mathbf{a}_{lat}\|^2 + w_d\|\mathbf{n} - \mathbf{a}_d\|^2, \f]
    t the alignment's target above. The orbit about the target moves the features little (L's
    weakest directions), so it takes the lateral term while the alignment holds e' along e with the
    directions that move the features: e does not turn towards the left null space of L, where
    \f$ \mathbf{J}_\nu \f$ vanishes and the norm law (4) with it. nu's dynamics are untouched.
  */
  void acceleration(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
                    const vpColVector &u, const Secondary &secondary, vpColVector &out) const;

  /*! Rate \f$ k_a \f$ (1/s) at which \f$ \mathbf{e}_\perp \f$ decays. */
  double kAlign() const { return m_kAlign; }

private:
  void solve(const NormTask &task, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
             const Secondary *secondary, vpColVector &out) const;

  double m_kAlign;
};
} // namespace visp_active
