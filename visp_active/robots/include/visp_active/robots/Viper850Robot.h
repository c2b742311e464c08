/*!
  \file Viper850Robot.h
  \brief ViSP's Viper 850 arm with the camera eye-in-hand, integrated in the loop's own time step.
*/
#pragma once

#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/robot/vpViper850.h>

#include <visp_active/robots/Robot.h>

namespace visp_active
{
/*!
  \class Viper850Robot
  \brief The Viper 850 of ViSP's model (vpViper850: kinematics, joint limits, eMc of its default
  camera) carrying the camera, the target fixed at fMo in its base frame.

  setVelocity() turns the camera twist into joint velocities through the robot Jacobian,
  \f$ \dot{\mathbf{q}} = {}^e\mathbf{J}_e^{-1}\,{}^e\mathbf{V}_c\,\mathbf{u} \f$, as vpSimulatorViper850
  does, and scales them uniformly when one exceeds the joint speed limit (vpSimulatorViper850's
  saturation: the direction is kept); velocity() is the twist these joint velocities give. move(dt)
  integrates the joints with explicit Euler in the loop's own step (vpSimulatorViper850 runs its
  own real-time thread, which would tie results to the machine's timing). The camera pose is
  \f$ {}^c\mathbf{M}_o = {}^f\mathbf{M}_c(\mathbf{q})^{-1}\,{}^f\mathbf{M}_o \f$.

  The robot stops with status "joint_limit" when a joint would pass its limit (it is held at the
  limit) and "singularity" when the configuration comes within vpSimulatorViper850's distance of
  one of the arm's three singularities (wrist: |sin q5| < 0.1; elbow: |a3 sin q3 + d4 cos q3| < 0.1 m;
  shoulder: the wrist centre within 0.1 m of the axis of joint 1), the message naming the joint.
*/
class Viper850Robot : public Robot
{
public:
  /*!
    \param q0 initial joint positions (rad, 6, within the limits), \param fMo the target's pose in
    the base frame, \param maxJointSpeed joint speed limit (rad/s, > 0).
  */
  Viper850Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxJointSpeed);

  /*! The configuration near which inverse kinematics picks its solution (rad): (0, -105, 220, 0,
      30, 0) deg, near which the default desired pose is reached, away from the joint limits and
      the wrist singularity. */
  static vpColVector homeJoints();
  /*! Forward kinematics: the camera pose fMc in the base frame at joints q (rad). */
  static vpHomogeneousMatrix cameraPoseAt(const vpColVector &q);
  /*! Joint positions that put the camera at cMo from a target at fMo, the inverse-kinematics
      solution nearest to \p guess; throws std::invalid_argument when the pose is out of reach. */
  static vpColVector solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                 const vpColVector &guess);

  std::string name() const override { return "viper850"; }
  const vpHomogeneousMatrix &cMo() const override { return m_cMo; }
  void setVelocity(const vpColVector &v) override;
  void move(double dt) override;
  vpColVector jointPositions() const override { return m_q; }
  vpColVector jointMargins() const override;
  /*!
    The arm's limits in the camera twist, at its configuration: the joint velocities
    \f$ \dot{\mathbf{q}} = {}^e\mathbf{J}_e^{-1}\,{}^e\mathbf{V}_c\,\mathbf{u} \f$ bounded by the joint speed
    limit, and nine margins with their rates: each joint's distance to its nearer limit (rad,
    band kJointBand of its range), and the distances to the three singularities beyond the
    distance at which the arm stops (wrist |sin q5| - 0.1, band 0.15; elbow and shoulder in metres,
    band 0.1 m).
  */
  bool motionLimits(MotionLimits &out) const override;
  /*! The fraction of a joint's range within which the controller moves away from its limit. */
  static constexpr double kJointBand = 0.1;

  /*! Joint velocities of the last command after saturation (rad/s). */
  const vpColVector &jointVelocities() const { return m_qDot; }
  /*! Lower joint limits of vpViper850 (rad, 6). */
  vpColVector jointMin() const { return m_model.getJointMin(); }
  /*! Upper joint limits of vpViper850 (rad, 6). */
  vpColVector jointMax() const { return m_model.getJointMax(); }
  /*! The joint speed limit (rad/s) setVelocity() saturates to. */
  double maxJointSpeed() const { return m_maxJointSpeed; }
  /*! The target's pose in the base frame. */
  const vpHomogeneousMatrix &fMo() const { return m_fMo; }

private:
  /*! The singularity the configuration q is near ("" if none). */
  std::string nearSingularity(const vpColVector &q) const;
  /*! cMo from the joints, after each change of m_q. */
  void updatePose();

  vpViper850 m_model;
  vpHomogeneousMatrix m_fMo, m_cMo;
  vpVelocityTwistMatrix m_eVc, m_cVe;
  vpColVector m_q, m_qDot;
  double m_maxJointSpeed;
};
} // namespace visp_active
