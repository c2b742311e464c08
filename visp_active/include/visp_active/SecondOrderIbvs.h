/*!
  \file SecondOrderIbvs.h
  \brief Classical second-order (acceleration-level) IBVS law, eq. (3) of Spica et al.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/Checks.h>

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

  double kp() const { return m_kp; }
  double kv() const { return m_kv; }

private:
  double m_kp, m_kv;
};

} // namespace visp_active
