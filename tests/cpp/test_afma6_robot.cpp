#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpMath.h>
#include <visp3/robot/vpRobot.h>

#include <visp_active/robots/Afma6Robot.h>
#include <visp_active/simulation/Scenario.h>

using namespace visp_active;

namespace
{
const double kPrismatic = 0.2, kRevolute = vpMath::rad(40);

Afma6Robot atDefaultInitialPose(double vMax = 0, double wMax = 0)
{
  const Scenario sc;
  return Afma6Robot(Afma6Robot::solveJoints(Afma6Robot::defaultTarget(), sc.cMo, Afma6Robot::homeJoints()),
                    Afma6Robot::defaultTarget(), kPrismatic, kRevolute, vMax, wMax);
}

vpColVector twist(const double (&v)[6])
{
  vpColVector u(6);
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = v[j];
  return u;
}
} // namespace

TEST(Afma6Robot, InverseKinematicsPutsTheCameraAtThePose)
{
  const Scenario sc;
  const Afma6Robot robot = atDefaultInitialPose();
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      EXPECT_NEAR(robot.cMo()[i][j], sc.cMo[i][j], 1e-9) << "forward(inverse(cMo)) = cMo";
  const Afma6Robot atHome(Afma6Robot::homeJoints(), Afma6Robot::defaultTarget(), kPrismatic, kRevolute);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      EXPECT_NEAR(atHome.cMo()[i][j], sc.cdMo[i][j], 1e-12) << "the default target: the desired pose at home";
}

TEST(Afma6Robot, ExecutedTwistIsTheCameraMotion)
{
  // As for the Viper 850: over h = 1e-6 s the camera moves by the executed twist to O(h).
  Afma6Robot robot = atDefaultInitialPose();
  const vpColVector u = twist({0.05, -0.02, 0.04, 0.1, -0.2, 0.15});
  robot.setVelocity(u);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], u[j], 1e-12) << "below the joint speed limits the command is executed";
  const vpHomogeneousMatrix before = robot.cMo();
  const double h = 1e-6;
  robot.move(h);
  const vpColVector moved = vpExponentialMap::inverse(before * robot.cMo().inverse(), h);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(moved[j], u[j], 1e-5);
}

TEST(Afma6Robot, PrismaticAndRevoluteJointsHaveTheirOwnSpeedLimits)
{
  // vpRobotAfma6: the prismatic joints in m/s, the revolute ones in rad/s; one scale for all,
  // the fastest joint relative to its limit at its limit.
  Afma6Robot robot = atDefaultInitialPose();
  robot.setVelocity(twist({0.5, 0.3, 0.2, 0, 0, 0}));
  const vpColVector &q1 = robot.jointVelocities();
  double worst = 0;
  for (unsigned int j = 0; j < 6; ++j)
    worst = std::max(worst, std::abs(q1[j]) / (j < 3 ? kPrismatic : kRevolute));
  EXPECT_NEAR(worst, 1, 1e-12) << "one joint at its limit";
  const vpColVector u = twist({0.5, 0.3, 0.2, 0, 0, 0});
  const double scale = robot.velocity()[0] / u[0];
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], scale * u[j], 1e-12) << "the direction kept";
  EXPECT_EQ(robot.maxPrismaticSpeed(), kPrismatic);
  EXPECT_EQ(robot.maxJointSpeed(), kRevolute);
}

TEST(Afma6Robot, PerAxisBoundsAreVpRobotsSaturation)
{
  // robot.max_translation_speed and max_rotation_speed: the twist scaled whole as
  // vpRobot::saturateVelocities scales it, before the joints (here below their limits).
  Afma6Robot robot = atDefaultInitialPose(0.02, 0.05);
  const vpColVector u = twist({0.05, -0.01, 0.03, 0.02, -0.01, 0.01});
  robot.setVelocity(u);
  vpColVector vMax(6, 0.02);
  for (unsigned int j = 3; j < 6; ++j)
    vMax[j] = 0.05;
  const vpColVector expected = vpRobot::saturateVelocities(u, vMax);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(robot.velocity()[j], expected[j], 1e-12) << j;
  MotionLimits limits;
  ASSERT_TRUE(robot.motionLimits(limits));
  ASSERT_EQ(limits.rates.getRows(), 12u) << "6 joints, then the 6 bounded axes";
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_EQ(limits.rates[6 + j][j], 1);
    EXPECT_EQ(limits.rateBound[6 + j], vMax[j]);
  }
}

TEST(Afma6Robot, RejectsAndStopsAtItsSingularity)
{
  vpColVector q = Afma6Robot::homeJoints();
  q[4] = vpMath::rad(88); // within 0.1 rad of 90 deg: vpSimulatorAfma6's singularity
  EXPECT_THROW(Afma6Robot(q, Afma6Robot::defaultTarget(), kPrismatic, kRevolute), std::invalid_argument);
  q[4] = vpMath::rad(80);
  Afma6Robot robot(q, Afma6Robot::defaultTarget(), kPrismatic, kRevolute);
  EXPECT_EQ(robot.nearSingularity(q), "");
  vpColVector u(6, 0.0);
  u[3] = 0.3;
  robot.setVelocity(u);
  if (robot.jointVelocities()[4] < 0)
    robot.setVelocity(-u);
  ASSERT_GT(robot.jointVelocities()[4], 0);
  for (int k = 0; k < 4000 && !robot.stopped(); ++k)
    robot.move(1e-3);
  ASSERT_EQ(robot.status(), "singularity");
  EXPECT_NE(robot.message().find("joint 5"), std::string::npos) << robot.message();
  EXPECT_NEAR(std::abs(robot.jointPositions()[4] - vpMath::rad(90)), 0.1, 1e-3) << "stopped at its distance";
}

TEST(Afma6Robot, MotionLimitsAreTheJointRatesAndTheMarginsWithTheirDerivatives)
{
  // As for the Viper 850 (the same central differences, h = 1e-6 s).
  vpColVector q = Afma6Robot::homeJoints();
  q[0] = 0.1;
  q[1] = -0.2;
  q[2] = 0.15;
  q[3] = 0.3;
  q[5] = -0.4;
  Afma6Robot robot(q, Afma6Robot::defaultTarget(), kPrismatic, kRevolute);
  MotionLimits limits;
  ASSERT_TRUE(robot.motionLimits(limits));
  ASSERT_NO_THROW(limits.validate());
  ASSERT_EQ(limits.margins.size(), 7u) << "6 joints and the wrist singularity";
  const vpColVector u = twist({0.03, -0.02, 0.04, 0.1, -0.15, 0.12});
  robot.setVelocity(u);
  const vpColVector qDot = limits.rates * u;
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_NEAR(qDot[j], robot.jointVelocities()[j], 1e-12);
    EXPECT_DOUBLE_EQ(limits.rateBound[j], j < 3 ? kPrismatic : kRevolute);
  }
  const double h = 1e-6;
  MotionLimits ahead, behind;
  Afma6Robot(q + qDot * h, Afma6Robot::defaultTarget(), kPrismatic, kRevolute).motionLimits(ahead);
  Afma6Robot(q - qDot * h, Afma6Robot::defaultTarget(), kPrismatic, kRevolute).motionLimits(behind);
  const vpColVector rates = limits.marginRates * u;
  for (unsigned int k = 0; k < 7; ++k)
    EXPECT_NEAR(rates[k], (ahead.margins[k] - behind.margins[k]) / (2 * h), 1e-7) << "margin " << k;
  EXPECT_NEAR(limits.margins[6], std::abs(q[4] - vpMath::rad(90)) - 0.1, 1e-12);
}
