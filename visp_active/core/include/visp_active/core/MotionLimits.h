/*!
  \file MotionLimits.h
  \brief The limits of the robot carrying the camera, as the controller sees them at one period.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \struct MotionLimits
  \brief What the robot cannot do, written in the camera twist u = (v, w) so that the controller
  needs no model of the robot: rates it bounds, and margins to limits it must keep away from.

  - **Rates**: \f$ |(\mathbf{A}\mathbf{u})_j| \le b_j \f$; for an arm, \f$ \mathbf{A} = \mathbf{J}^{-1} \f$ maps
    the twist to the joint velocities and b the joint speed limits.
  - **Margins**: \f$ m_k \ge 0 \f$ is the distance to a limit (a joint limit, a singularity), in any
    unit, and \f$ \dot m_k = \mathbf{G}_k\mathbf{u} \f$ its rate. Below \f$ m_k < \beta_k \f$ (the band)
    the controller moves away in the null space of its main task.

  ActiveServo::setMotionLimits() takes them at each period (they change with the configuration);
  Viper850Robot::motionLimits() gives the Viper 850's. Empty matrices: no limit of that kind.
*/
struct MotionLimits {
  vpMatrix rates;        //!< A (m x 6): the rates a twist drives
  vpColVector rateBound; //!< b (m): |A u|_j <= b_j, b_j > 0
  vpMatrix marginRates;  //!< G (p x 6): the rates of the margins, m' = G u
  vpColVector margins;   //!< m (p): the distance to each limit, >= 0
  vpColVector bands;     //!< beta (p): the null-space motion moves away below this margin, > 0

  /*! Throws std::invalid_argument naming the member when the sizes disagree or a value is not finite
      (or a bound or band not positive). */
  void validate() const;
  /*! No limit at all. */
  bool empty() const { return rates.getRows() == 0 && marginRates.getRows() == 0; }
};
} // namespace visp_active
