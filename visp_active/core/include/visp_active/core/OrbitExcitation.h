/*!
  \file OrbitExcitation.h
  \brief The excitation of the bounded active term: an orbit about the target along a lateral
  direction of the camera that turns slowly, as fast as the robot's bounds let it.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/core/TwistProjection.h>

namespace visp_active
{
/*!
  \class OrbitExcitation
  \brief Where the bounded active term (ExcitationMode::Bounded) moves the camera (ours).

  For a point, \f$ \boldsymbol\Omega_i^T = (x_i v_z - v_x,\ y_i v_z - v_y) \f$: a lateral translation
  \f$ \mathbf{v} = \lambda(\cos\theta, \sin\theta, 0) \f$ excites every point alike,
  \f$ \sigma_i^2 = \lambda^2 \f$, so the weakest point's excitation is the lateral speed, where the
  approach along the optical axis that the mean \f$ \sigma^2 \f$ rewards excites the points near the
  image centre least. The observer converges at \f$ \sqrt\alpha\sigma_i \f$ only while the direction
  \f$ \mathbf{n}_i \f$ of \f$ \boldsymbol\Omega_i \f$ holds still (the swirl, Observer), so the direction
  \f$ \theta \f$ is held in the camera frame and turns at most \p turnRate.

  The twist along \f$ \theta \f$ is the orbit about the target: the twist of lateral velocity
  \f$ \boldsymbol\phi = (\cos\theta, \sin\theta) \f$ that moves the features least, within the null
  space of the main task's rows M (\f$ \mathbf{M}\mathbf{q} = 0 \f$, \f$ \mathbf{q} = \mathbf{Z}\mathbf{y} \f$
  with Z an orthonormal basis of that null space):
  \f[ \mathbf{q}(\theta) = \arg\min_{\mathbf{q} = \mathbf{Z}\mathbf{y}} \|\mathbf{L}\mathbf{q}\|^2 + \epsilon\|\mathbf{q}\|^2
      + w\,\|(q_x, q_y) - \boldsymbol\phi\|^2, \f]
  linear in \f$ \boldsymbol\phi \f$, with w large (kLateralWeight) so that the lateral velocity is
  \f$ \boldsymbol\phi \f$ wherever the null space has it, and \f$ \epsilon \f$ small (kRegularisation)
  for the directions L does not see.
*/
class OrbitExcitation
{
public:
  /*! \param turnRate the fastest the direction may turn (rad/s, > 0). */
  explicit OrbitExcitation(double turnRate);

  /*! Forgets the direction: the next update() picks the best one at once (a new excitation). */
  void reset();

  /*!
    One period: the orbits at (L, M), the direction turned towards the best over \p h seconds, and
    twist() along it. \param L the interaction matrix (2N x 6), \param main the main task's rows M
    (k x 6, k < 6, independent), \param bounds the robot's bounds of this period, \param from the
    twist of the main task (6, within the bounds), \param speed the lateral speed asked (m/s, >= 0),
    \param h the period (s, >= 0). Throws std::invalid_argument for wrong sizes, a non-finite
    \p from, a negative or non-finite \p speed or \p h; std::domain_error when L or M are not
    usable (requireUsable), the rows of M are dependent or the orbit's system is singular.
  */
  void update(const vpMatrix &L, const vpMatrix &main, const TwistProjection &bounds, const vpColVector &from,
              double speed, double h);

  /*! The orbit twist along the direction, q(theta) (6), of lateral velocity phi where M allows it. */
  const vpColVector &twist() const { return m_q; }
  /*! The direction theta in the camera's x-y plane (rad). */
  double angle() const { return m_theta; }
  /*! The lateral speed the bounds let the orbit reach along theta, at most the speed asked (m/s). */
  double reachableSpeed() const { return m_reachable; }
  /*! The fastest the direction turns (rad/s). */
  double turnRate() const { return m_turnRate; }

  /*! Directions compared around the circle. */
  static constexpr unsigned int kCandidates = 12;
  /*! w: the weight of the lateral velocity against \f$ \|\mathbf{L}\mathbf{q}\|^2 \f$, whose entries are
      of order 1 (L's largest singular values are 3 to 5 at the project's poses). */
  static constexpr double kLateralWeight = 1e4;
  /*! \f$ \epsilon \f$: the least cost of a twist, for the directions of the null space L does not see. */
  static constexpr double kRegularisation = 1e-6;

private:
  void orbitAt(double theta, vpColVector &q) const; // from m_Q0, m_Q1
  double lateralSpeed(const vpColVector &q, const TwistProjection &bounds, const vpColVector &from, double speed) const;
  double reachAt(double theta, const TwistProjection &bounds, const vpColVector &from, double speed); // via m_candidate

  double m_turnRate, m_theta = 0, m_reachable = 0;
  bool m_chosen = false;
  vpColVector m_q = vpColVector(6, 0.0), m_Q0 = vpColVector(6, 0.0), m_Q1 = vpColVector(6, 0.0),
              m_candidate = vpColVector(6, 0.0);
};
} // namespace visp_active
