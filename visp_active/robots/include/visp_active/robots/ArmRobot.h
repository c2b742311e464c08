/*!
  \file ArmRobot.h
  \brief A six-joint arm carrying the camera eye-in-hand, integrated in the loop's own time step.
*/
#pragma once

#include <string>

#include <visp3/core/vpVelocityTwistMatrix.h>

#include <visp_active/robots/Robot.h>

namespace visp_active
{
/*!
  \class ArmRobot
  \brief What ViSP's arms share, as the loop sees them (Viper850Robot, Afma6Robot): six joints q
  carrying the camera at \f$ {}^e\mathbf{M}_c \f$, the target fixed at fMo in the base frame.

  setVelocity() bounds the camera twist per axis when RobotSettings::maxTranslationSpeed or
  maxRotationSpeed is set (vpRobot::saturateVelocities, in the camera frame, as ViSP's robots do),
  turns it into joint velocities through the robot Jacobian,
  \f$ \dot{\mathbf{q}} = {}^e\mathbf{J}_e^{-1}\,{}^e\mathbf{V}_c\,\mathbf{u} \f$, and scales them uniformly when
  one exceeds its joint speed limit (the direction is kept, as vpSimulatorViper850 does);
  velocity() is the twist these joint velocities give. move(dt) integrates the joints with
  explicit Euler in the loop's own step (ViSP's simulators run their own real-time thread, which
  would tie results to the machine's timing). The camera pose is
  \f$ {}^c\mathbf{M}_o = {}^f\mathbf{M}_c(\mathbf{q})^{-1}\,{}^f\mathbf{M}_o \f$.

  The arm stops with status "joint_limit" when a joint would pass its limit (it is held at the
  limit) and "singularity" when a singularity's distance (singularities()) falls below 0, the
  message naming the joint.
*/
class ArmRobot : public Robot
{
public:
  const vpHomogeneousMatrix &cMo() const override { return m_cMo; }
  void setVelocity(const vpColVector &v) override;
  void move(double dt) override;
  vpColVector jointPositions() const override { return m_q; }
  vpColVector jointMargins() const override;
  /*!
    The arm's limits in the camera twist, at its configuration: the joint velocities
    \f$ \dot{\mathbf{q}} = {}^e\mathbf{J}_e^{-1}\,{}^e\mathbf{V}_c\,\mathbf{u} \f$ bounded by the joint speed
    limits, then the per-axis bounds of the twist (one row per bounded component); as margins,
    each joint's distance to its nearer limit (its unit, band kJointBand of its range), then the
    distance to each singularity beyond the distance at which the arm stops, with its band.
  */
  bool motionLimits(MotionLimits &out) const override;
  /*! The fraction of a joint's range within which the controller moves away from its limit. */
  static constexpr double kJointBand = 0.1;

  /*! Joint velocities of the last command after saturation (rad/s, or m/s for a prismatic joint). */
  const vpColVector &jointVelocities() const { return m_qDot; }
  /*! Lower joint limits (6). */
  const vpColVector &jointMin() const { return m_qMin; }
  /*! Upper joint limits (6). */
  const vpColVector &jointMax() const { return m_qMax; }
  /*! The joint speed limits setVelocity() scales to (6). */
  const vpColVector &jointSpeedLimits() const { return m_speedLimits; }
  /*! The target's pose in the base frame. */
  const vpHomogeneousMatrix &fMo() const { return m_fMo; }
  /*! The singularity the configuration q is near ("" if none). */
  std::string nearSingularity(const vpColVector &q) const;

protected:
  /*! A distance of the configuration to one of the arm's singularities: the arm stops where it
      falls below 0; within \p band of it the controller moves away. */
  struct Singularity {
    const char *name;    //!< what the stop's message names ("wrist singularity (joint 5 near 0 deg)")
    double distance;     //!< in its own unit; the stop at 0
    double band;         //!< > 0
    double gradient[6];  //!< d distance / d q
  };
  /*! The most singularities an arm has. */
  static constexpr unsigned int kMaxSingularities = 4;

  /*!
    The derived constructor then calls initialise() with the initial joints, which it checks (the
    kinematics are the derived class's).
    \param fMo the target's pose in the base frame
    \param eMc the camera on the end effector
    \param qMin the lower joint limits
    \param qMax the upper joint limits
    \param speedLimits the joint speed limits (6, > 0)
    \param maxTranslationSpeed the per-axis bound of the twist's translation (m/s; 0: none)
    \param maxRotationSpeed the per-axis bound of the twist's rotation (rad/s; 0: none)
  */
  ArmRobot(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &eMc, const vpColVector &qMin,
           const vpColVector &qMax, const vpColVector &speedLimits, double maxTranslationSpeed,
           double maxRotationSpeed);
  /*! Checks the initial joints \p q0 (6, within the limits, away from every singularity) and sets
      the pose; throws std::invalid_argument. */
  void initialise(const vpColVector &q0);

  /*! The robot Jacobian \f$ {}^e\mathbf{J}_e(\mathbf{q}) \f$ (6x6). */
  virtual void jacobian(const vpColVector &q, vpMatrix &eJe) const = 0;
  /*! Forward kinematics \f$ {}^f\mathbf{M}_c(\mathbf{q}) \f$. */
  virtual vpHomogeneousMatrix cameraPose(const vpColVector &q) const = 0;
  /*! The distances to the arm's singularities at q into \p out (at most kMaxSingularities); returns
      how many. */
  virtual unsigned int singularities(const vpColVector &q, Singularity *out) const = 0;
  /*! True for a prismatic joint (its position in m, its speed in m/s); revolute by default. */
  virtual bool prismatic(unsigned int j) const
  {
    (void)j;
    return false;
  }
  /*! "joint 1", ...: how the messages name a joint. */
  static std::string jointName(unsigned int j);
  /*! A position of joint j as the messages give it: "12.5 deg", or "0.3 m" for a prismatic joint. */
  std::string jointValue(unsigned int j, double q) const;

private:
  void updatePose(); // cMo from the joints, after each change of m_q

  vpHomogeneousMatrix m_fMo, m_cMo;
  vpVelocityTwistMatrix m_eVc, m_cVe;
  vpColVector m_qMin, m_qMax, m_speedLimits, m_q, m_qDot, m_bounded;
};
} // namespace visp_active
