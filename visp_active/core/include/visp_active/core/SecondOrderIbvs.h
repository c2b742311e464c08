/*!
  \file SecondOrderIbvs.h
  \brief Classical second-order (acceleration-level) IBVS law, eq. (3) of Spica et al.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class SecondOrderIbvs
  \brief \f$ \dot{\mathbf{u}} = \mathbf{L}^\dagger(-k_v\dot{\mathbf{e}} - k_p\mathbf{e} - \dot{\mathbf{L}}\mathbf{u}) \f$,
  eq. (3), with \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$.

  It asks \f$ \ddot{\mathbf{e}} = -k_v\dot{\mathbf{e}} - k_p\mathbf{e} \f$ in the least-squares sense. The
  secondary term \f$ (\mathbf{I} - \mathbf{L}^\dagger\mathbf{L})\mathbf{r} \f$ of eq. (3) is omitted: with
  N >= 3 points L has rank 6 and that projector is zero, the very reason for the norm task (4).
*/
class SecondOrderIbvs
{
public:
  /*! \param kp proportional gain (> 0), \param kv derivative gain (> 0). */
  SecondOrderIbvs(double kp, double kv);

  /*!
    Camera acceleration of eq. (3).
    \param e visual error s - s* (2N), \param L interaction matrix (2N x 6),
    \param Ldot its time derivative (2N x 6), \param u current twist (6).
  */
  vpColVector acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u) const;
  /*! The same into \p out (6), without allocating. L^+ comes from the normal equations
      \f$ \mathbf{L}^T\mathbf{L}\,\dot{\mathbf{u}} = \mathbf{L}^T\mathbf{b} \f$ (Cholesky) while L is well conditioned,
      from ViSP's SVD (vpMatrix::pseudoInverse) when it is not. */
  void acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
                    vpColVector &out) const;

  /*!
    Eq. (3) with its weakest directions freed for a secondary term (ours): with
    \f$ \mathbf{L}^T\mathbf{L} = \sum_i \lambda_i\mathbf{v}_i\mathbf{v}_i^T \f$, the law regulates e along the
    6 - \p freed dominant directions,
    \f[ \dot{\mathbf{u}} = \sum_{i\,\mathrm{dominant}} \mathbf{v}_i\,\frac{\mathbf{v}_i^T\mathbf{L}^T\mathbf{b}}{\lambda_i}
        + \sum_{i\,\mathrm{freed}} \mathbf{v}_i\mathbf{v}_i^T\mathbf{r}, \qquad
        \mathbf{b} = -k_v\dot{\mathbf{e}} - k_p\mathbf{e} - \dot{\mathbf{L}}\mathbf{u}, \f]
    the truncated pseudo-inverse of L (its singular vectors \f$ \mathbf{u}_i = \mathbf{L}\mathbf{v}_i/\sqrt{\lambda_i} \f$
    of the dominant directions get exactly \f$ \ddot{e}_i = -k_v\dot e_i - k_p e_i \f$, the freed part
    does not reach them), and r moves the camera along the freed directions, which change the
    features \f$ \sqrt{\lambda_i} \f$ per unit of twist only. For N coplanar points the two weakest
    are the orbits about the target (0.018 against 4.48 at the default desired pose): below
    nu_switch, where law (4) is not used, they are the freedom left to excite the observer.
    \p freed in [0, 5]; 0 is acceleration().
  */
  void acceleration(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
                    const vpColVector &r, unsigned int freed, vpColVector &out) const;

  /*! The projector \f$ \sum_{i\,\mathrm{freed}} \mathbf{v}_i\mathbf{v}_i^T \f$ onto the \p freed weakest
      directions of L (6x6), into \p P. */
  static void freedProjector(const vpMatrix &L, unsigned int freed, vpMatrix &P);

  /*! The same projector into \p P, and the 6 - \p freed dominant directions \f$ \mathbf{v}_i^T \f$ as the rows
      of \p dominant ((6 - freed) x 6): the main task of law (3) with its weakest directions freed. */
  static void freedProjector(const vpMatrix &L, unsigned int freed, vpMatrix &P, vpMatrix &dominant);

  /*! Proportional gain \f$ k_p \f$ of (3). */
  double kp() const { return m_kp; }
  /*! Derivative gain \f$ k_v \f$ of (3). */
  double kv() const { return m_kv; }

private:
  double m_kp, m_kv;
};

} // namespace visp_active
