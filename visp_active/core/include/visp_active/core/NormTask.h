/*!
  \file NormTask.h
  \brief Second-order regulation of the error norm with the large projection operator, eq. (4).
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpRowVector.h>

namespace visp_active
{
/*!
  \class NormTask
  \brief Main task \f$ \nu = \|\mathbf{e}\| \f$ of eq. (4):

  \f[ \dot{\mathbf{u}} = \mathbf{J}_\nu^\dagger(-k_v\dot\nu - k_p\nu - \dot{\mathbf{J}}_\nu\mathbf{u})
      + (\mathbf{I}_6 - \mathbf{J}_\nu^\dagger\mathbf{J}_\nu)\mathbf{r} \f]

  with \f$ \mathbf{J}_\nu = \mathbf{e}^T\mathbf{L}/\nu \f$ (1x6), \f$ \dot\nu = \mathbf{J}_\nu\mathbf{u} \f$ and
  \f$ \dot{\mathbf{J}}_\nu = (\dot{\mathbf{e}}^T\mathbf{L} + \mathbf{e}^T\dot{\mathbf{L}} - \dot\nu\mathbf{J}_\nu)/\nu \f$,
  \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$. The projector has rank 5, leaving five degrees of
  freedom to the secondary term r. \f$ \dot{\mathbf{J}}_\nu \f$ grows like \f$ 1/\nu \f$: the task is
  singular at e = 0 and must be left before (see SwitchingPhases).

  Use: update() with the current error, interaction matrix, its derivative and twist, then
  acceleration(r) or the accessors.
*/
class NormTask
{
public:
  /*! \param kp proportional gain (> 0), \param kv derivative gain (> 0). */
  NormTask(double kp, double kv);

  /*! Evaluates nu, nu', J_nu, J_nu', J_nu^+ at (e, L, Ldot, u); throws if nu = 0. */
  void update(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u);

  /*! \f$ \nu = \|\mathbf{e}\| \f$. */
  double nu() const { return m_nu; }
  /*! \f$ \dot\nu = \mathbf{J}_\nu \mathbf{u} \f$. */
  double nuDot() const { return m_nuDot; }
  /*! \f$ \mathbf{J}_\nu \f$ (1x6). */
  const vpRowVector &jacobian() const { return m_J; }
  /*! \f$ \dot{\mathbf{J}}_\nu \f$ (1x6). */
  const vpRowVector &jacobianDerivative() const { return m_Jdot; }
  /*! \f$ \mathbf{J}_\nu^\dagger = \mathbf{J}_\nu^T / \|\mathbf{J}_\nu\|^2 \f$ (6x1). */
  const vpColVector &jacobianPseudoInverse() const { return m_Jpinv; }
  /*! \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$ (2N). */
  const vpColVector &eDot() const { return m_eDot; }
  /*! Large projection operator \f$ \mathbf{P} = \mathbf{I}_6 - \mathbf{J}_\nu^\dagger\mathbf{J}_\nu \f$ (6x6). */
  vpMatrix projector() const;
  /*! The same into \p P (6x6), resized only when its size differs. */
  void projector(vpMatrix &P) const;
  /*! \f$ \mathbf{P}\mathbf{r} \f$ without forming P. */
  vpColVector project(const vpColVector &r) const;
  /*! The same into \p out (6); \p out may be \p r. */
  void project(const vpColVector &r, vpColVector &out) const;
  /*! Main-task part \f$ \mathbf{J}_\nu^\dagger(-k_v\dot\nu - k_p\nu - \dot{\mathbf{J}}_\nu\mathbf{u}) \f$ (6). */
  const vpColVector &mainAcceleration() const { return m_main; }
  /*! eq. (4): mainAcceleration() + P r. */
  vpColVector acceleration(const vpColVector &r) const;
  /*! The same into \p out (6), without allocating; \p out may be \p r. */
  void acceleration(const vpColVector &r, vpColVector &out) const;

  /*! Proportional gain \f$ k_p \f$ of (4). */
  double kp() const { return m_kp; }
  /*! Derivative gain \f$ k_v \f$ of (4). */
  double kv() const { return m_kv; }

private:
  double m_kp, m_kv;
  double m_nu = 0, m_nuDot = 0;
  vpRowVector m_J, m_Jdot;
  vpColVector m_Jpinv, m_eDot, m_main;
};
} // namespace visp_active
