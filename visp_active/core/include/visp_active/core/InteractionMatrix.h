/*!
  \file InteractionMatrix.h
  \brief Interaction matrix of N point features and its time derivative.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class InteractionMatrix
  \brief \f$ \mathbf{L}(\mathbf{s}, \boldsymbol\chi) \f$ with \f$ \dot{\mathbf{s}} = \mathbf{L}\mathbf{u} \f$,
  stacked 2x6 blocks per point (the same matrix as vpFeaturePoint::interaction with Z = 1/chi), and
  \f$ \dot{\mathbf{L}} \f$ for the second-order laws (3) and (4).
*/
class InteractionMatrix
{
public:
  /*! \f$ \mathbf{L}(\mathbf{s}, \boldsymbol\chi) \f$, 2N x 6. */
  static vpMatrix compute(const vpColVector &s, const vpColVector &chi);
  /*! The same into \p L, resized only when its size differs (no allocation in a loop). */
  static void compute(const vpColVector &s, const vpColVector &chi, vpMatrix &L);

  /*!
    \f$ \dot{\mathbf{L}} = \partial_\mathbf{s}\mathbf{L}\,\dot{\mathbf{s}} + \partial_\chi \mathbf{L}\,\dot\chi \f$, 2N x 6,
    given the feature velocity sDot and the velocity chiDot of the chi the law uses
    (for example f_u of the model where the observer runs, 0 for a constant chi).
  */
  static vpMatrix derivative(const vpColVector &s, const vpColVector &chi, const vpColVector &sDot,
                             const vpColVector &chiDot);
  /*! The same into \p Ldot, resized only when its size differs. */
  static void derivative(const vpColVector &s, const vpColVector &chi, const vpColVector &sDot,
                         const vpColVector &chiDot, vpMatrix &Ldot);
};
} // namespace visp_active
