#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpMath.h>
#include <visp3/robot/vpRobot.h>

#include <visp_active/simulation/Scenario.h>
#include <visp_active/robots/Viper850Robot.h>

using namespace visp_active;

namespace
{
Viper850Robot atDefaultInitialPose(double maxJointSpeed = vpMath::rad(40))
{
  const Scenario sc;
  return Viper850Robot(Viper850Robot::solveJoints(Viper850Robot::defaultTarget(), sc.cMo, Viper850Robot::homeJoints()),
                       Viper850Robot::defaultTarget(), maxJointSpeed);
}

/*! The camera twist that moves a pose A to B in time h: log(A B^-1) / h in the camera frame at A. */
vpColVector twistBetween(const vpHomogeneousMatrix &cMoA, const vpHomogeneousMatrix &cMoB, double h)
{
  return vpExponentialMap::inverse(cMoA * cMoB.inverse(), h);
}
} // namespace

TEST(Viper850Robot, InverseKinematicsPutsTheCameraAtThePose)
{
  const Scenario sc;
  const Viper850Robot robot = atDefaultInitialPose();
  const vpHomogeneousMatrix cMo = robot.cMo();
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      EXPECT_NEAR(cMo[i][j], sc.cMo[i][j], 1e-9) << "forward(inverse(cMo)) = cMo";
}

TEST(Viper850Robot, ExecutedTwistIsTheCameraMotion)
{
  // Finite differences of the true kinematics: over a short step the camera moves by the executed
  // twist to first order, the error O(h) from the Euler step of the joints (h = 1e-6: about 1e-6 |u|).
  Viper850Robot robot = atDefaultInitialPose();
  vpColVector u(6);
  const double v[6] = {0.05, -0.02, 0.04, 0.1, -0.2, 0.15};
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = v[j];
  robot.setVelocity(u);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], u[j], 1e-12) << "below the joint speed limit the command is executed";
  const vpHomogeneousMatrix before = robot.cMo();
  const double h = 1e-6;
  robot.move(h);
  const vpColVector moved = twistBetween(before, robot.cMo(), h);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(moved[j], u[j], 1e-5);
}

TEST(Viper850Robot, JointSpeedSaturationKeepsTheDirection)
{
  Viper850Robot robot = atDefaultInitialPose(vpMath::rad(10));
  vpColVector u(6, 0.0);
  u[2] = 0.5; // far faster than 10 deg/s on the joints allow
  u[5] = 1.0;
  robot.setVelocity(u);
  EXPECT_NEAR(robot.jointVelocities().getMaxValue() > -robot.jointVelocities().getMinValue()
                  ? robot.jointVelocities().getMaxValue()
                  : -robot.jointVelocities().getMinValue(),
              vpMath::rad(10), 1e-12)
      << "the fastest joint runs at its limit";
  const double scale = robot.velocity()[5] / u[5];
  EXPECT_LT(scale, 1);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], scale * u[j], 1e-12) << "the executed twist is the command scaled";
}

TEST(Viper850Robot, StopsAtAJointLimitNamingTheJoint)
{
  const Scenario sc;
  vpColVector q = Viper850Robot::homeJoints();
  q[4] = vpMath::rad(119.9); // joint 5, 0.1 deg below its 120 deg limit
  Viper850Robot robot(q, Viper850Robot::defaultTarget(), vpMath::rad(40));
  EXPECT_NEAR(vpMath::deg(robot.jointMargins()[4]), 0.1, 1e-9);
  vpColVector u(6, 0.0);
  u[3] = 0.3; // a rotation of the camera; its sign chosen so that joint 5 turns towards its limit
  robot.setVelocity(u);
  if (robot.jointVelocities()[4] < 0)
    robot.setVelocity(-u);
  ASSERT_GT(robot.jointVelocities()[4], 0);
  for (int k = 0; k < 2000 && !robot.stopped(); ++k)
    robot.move(1e-3);
  ASSERT_EQ(robot.status(), "joint_limit");
  EXPECT_NE(robot.message().find("joint 5"), std::string::npos) << robot.message();
  EXPECT_NEAR(vpMath::deg(robot.jointPositions()[4]), 120, 1e-9) << "held at the limit";
  EXPECT_EQ(robot.velocity().frobeniusNorm(), 0);
}

TEST(Viper850Robot, RejectsSingularAndOutOfRangeConfigurations)
{
  const Scenario sc;
  vpColVector q = Viper850Robot::homeJoints();
  q[4] = vpMath::rad(3); // |sin q5| < 0.1: the wrist singularity
  EXPECT_THROW(Viper850Robot(q, Viper850Robot::defaultTarget(), 1), std::invalid_argument);
  q[4] = vpMath::rad(130); // beyond joint 5's 120 deg
  EXPECT_THROW(Viper850Robot(q, Viper850Robot::defaultTarget(), 1), std::invalid_argument);
  EXPECT_THROW(Viper850Robot::solveJoints(Viper850Robot::defaultTarget(), Scenario::poseFromDegrees(0, 0, 3, 0, 0, 0),
                                          Viper850Robot::homeJoints()),
               std::invalid_argument)
      << "3 m away is out of reach";
}

TEST(Viper850Robot, MotionLimitsAreTheJointRatesAndTheMarginsWithTheirDerivatives)
{
  // The rates A u are the joint velocities setVelocity() commands (below the speed limit); the
  // margin rates G u are the margins' derivatives along the motion: central differences over
  // +-h of the joints moved by q' = A u (h = 1e-6 s: truncation h^2 |m'''| ~ 1e-12, rounding
  // eps / h ~ 1e-10, so 1e-7 catches a wrong term of order 0.01).
  const Scenario sc;
  vpColVector q = Viper850Robot::homeJoints();
  q[0] = 0.2; // off the middle of each range, where the nearer limit changes and the margin has a kink
  q[1] += 0.3;
  q[2] -= 0.4;
  q[3] = -0.3;
  q[4] = 0.5;
  q[5] = 0.7;
  const double speed = vpMath::rad(40);
  Viper850Robot robot(q, Viper850Robot::defaultTarget(), speed);
  MotionLimits limits;
  ASSERT_TRUE(robot.motionLimits(limits));
  ASSERT_NO_THROW(limits.validate());
  ASSERT_EQ(limits.margins.size(), 9u);
  vpColVector u(6);
  const double v[6] = {0.03, -0.02, 0.04, 0.1, -0.15, 0.12};
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = v[j];
  robot.setVelocity(u);
  const vpColVector qDot = limits.rates * u;
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_NEAR(qDot[j], robot.jointVelocities()[j], 1e-12);
    EXPECT_DOUBLE_EQ(limits.rateBound[j], speed);
  }
  const double h = 1e-6;
  MotionLimits ahead, behind;
  Viper850Robot(q + qDot * h, Viper850Robot::defaultTarget(), speed).motionLimits(ahead);
  Viper850Robot(q - qDot * h, Viper850Robot::defaultTarget(), speed).motionLimits(behind);
  const vpColVector rates = limits.marginRates * u;
  for (unsigned int k = 0; k < 9; ++k) {
    EXPECT_NEAR(rates[k], (ahead.margins[k] - behind.margins[k]) / (2 * h), 1e-7) << "margin " << k;
    EXPECT_GT(limits.bands[k], 0) << "margin " << k;
  }
  // the margins themselves: the joints' to their nearer limit, the wrist's |sin q5| - 0.1
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(limits.margins[j], robot.jointMargins()[j], 1e-12);
  EXPECT_NEAR(limits.margins[6], std::sin(0.5) - 0.1, 1e-12);
}

TEST(Viper850Robot, PerAxisBoundsComeBeforeTheJointsAsInViSP)
{
  // vpSimulatorViper850: the camera twist saturated per axis (vpRobot::saturateVelocities, ViSP's
  // 0.2 m/s and 0.7 rad/s), then the joint speeds; and the servo sees both in MotionLimits.
  const Scenario sc;
  Viper850Robot robot(Viper850Robot::solveJoints(Viper850Robot::defaultTarget(), sc.cMo, Viper850Robot::homeJoints()),
                      Viper850Robot::defaultTarget(), vpMath::rad(40), 0.2, 0.7);
  vpColVector u(6);
  const double v[6] = {0.4, -0.1, 0.05, 0.2, 0.1, -0.3};
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = v[j];
  robot.setVelocity(u);
  vpColVector vMax(6, 0.2);
  for (unsigned int j = 3; j < 6; ++j)
    vMax[j] = 0.7;
  const vpColVector axes = vpRobot::saturateVelocities(u, vMax);
  double scale = 1; // then the joints, one scale for all
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_LE(std::abs(robot.jointVelocities()[j]), vpMath::rad(40) * (1 + 1e-12));
  scale = robot.velocity()[0] / axes[0];
  EXPECT_LE(scale, 1 + 1e-12);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], scale * axes[j], 1e-12) << j;
  MotionLimits limits;
  ASSERT_TRUE(robot.motionLimits(limits));
  ASSERT_EQ(limits.rates.getRows(), 12u);
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_EQ(limits.rates[6 + j][j], 1);
    EXPECT_EQ(limits.rateBound[6 + j], vMax[j]);
  }
}
