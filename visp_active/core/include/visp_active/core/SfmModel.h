/*!
  \file SfmModel.h
  \brief Structure-from-motion model of point features, eq. (1) of Spica et al.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class SfmModel
  \brief The SfM dynamics of N point features, eq. (1):

  \f[ \dot{\mathbf{s}}_i = \mathbf{f}_m(\mathbf{s}_i, \boldsymbol\omega) + \boldsymbol\Omega_i^T \chi_i, \qquad
      \dot\chi_i = f_u(\mathbf{s}_i, \chi_i, \mathbf{u}) \f]

  with \f$ \mathbf{s}_i = (x_i, y_i) \f$ normalized coordinates, \f$ \chi_i = 1/Z_i \f$,
  \f$ \mathbf{u} = (\mathbf{v}, \boldsymbol\omega) \f$ the camera twist in the camera frame, and

  - \f$ \mathbf{f}_m = [[x y, -(1+x^2), y], [1+y^2, -x y, -x]]\,\boldsymbol\omega \f$
  - \f$ \boldsymbol\Omega_i = [x v_z - v_x,\; y v_z - v_y] \f$ (1x2)
  - \f$ f_u = v_z \chi^2 + (y \omega_x - x \omega_y) \chi \f$

  Vectors are stacked per point: s = (x_1, y_1, ..., x_N, y_N), chi = (chi_1, ..., chi_N),
  u = (v_x, v_y, v_z, w_x, w_y, w_z). Every function takes the whole twist u; f_m reads only
  its angular part and Omega only its linear part.
*/
class SfmModel
{
public:
  /*! The most points a scene, a servo's run or a recording may have (a control period is linear in
      their number, a validation too): Scenario's and the recording reader's bound. */
  static constexpr unsigned int kMaxPoints = 10000;
  /*! Number of points in a stacked feature vector s (size 2N); throws std::invalid_argument if odd. */
  static unsigned int pointCount(const vpColVector &s);

  /*! \f$ \mathbf{f}_m(\mathbf{s}, \boldsymbol\omega) \f$ stacked, size 2N. eq. (1) */
  static vpColVector fm(const vpColVector &s, const vpColVector &u);

  /*! \f$ \boldsymbol\Omega(\mathbf{s}, \mathbf{v}) \f$, N x 2N, block diagonal with the rows Omega_i. eq. (1) */
  static vpMatrix omega(const vpColVector &s, const vpColVector &u);

  /*! \f$ f_u(\mathbf{s}, \boldsymbol\chi, \mathbf{u}) \f$ stacked, size N. eq. (1) */
  static vpColVector fu(const vpColVector &s, const vpColVector &chi, const vpColVector &u);

  /*! \f$ \dot{\mathbf{s}} = \mathbf{f}_m + \boldsymbol\Omega^T \boldsymbol\chi \f$, size 2N. eq. (1) */
  static vpColVector sDot(const vpColVector &s, const vpColVector &chi, const vpColVector &u);

  /*! \f$ \sigma_i^2 = \|\boldsymbol\Omega_i\|^2 \f$ per point, size N: the eigenvalues of
      \f$ \boldsymbol\Omega \boldsymbol\Omega^T \f$ that set the observer's convergence rate. */
  static vpColVector sigmaSquared(const vpColVector &s, const vpColVector &u);

  /*! Mean excitation \f$ \sigma^2 = \frac{1}{N} \sum_i \sigma_i^2 \f$ (paper Sect. IV). */
  static double meanSigmaSquared(const vpColVector &s, const vpColVector &u);

  /*! \f$ \nabla_\mathbf{u} \sigma^2 \f$ of the mean excitation, size 6 (its angular part is 0). */
  static vpColVector meanSigmaSquaredGradient(const vpColVector &s, const vpColVector &u);

  /*! Throws std::invalid_argument unless s has 2N entries, chi N and u 6 (chi may be skipped). */
  static void checkSizes(const vpColVector &s, const vpColVector *chi, const vpColVector &u, const char *where);
};
} // namespace visp_active
