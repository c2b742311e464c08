#include <gtest/gtest.h>

#include <visp3/core/vpExponentialMap.h>

#include <visp_active/robots/FreeCamera.h>
#include <visp_active/simulation/Scenario.h>

using namespace visp_active;

TEST(FreeCamera, ConstantTwistComposesToItsExponential)
{
  // Closed form: a constant body twist moves the camera by exp(u T); 1000 steps of exp(u dt) compose
  // to it exactly in exact arithmetic, so only rounding (1e-12 over 1000 products) separates them.
  const vpHomogeneousMatrix cMo0 = Scenario::poseFromDegrees(0.05, -0.03, 0.65, 10, -15, 30);
  FreeCamera camera(cMo0);
  vpColVector u(6);
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = 0.1 * (j % 2 ? -1.0 : 1.0) * (j + 1);
  camera.setVelocity(u);
  for (int k = 0; k < 1000; ++k)
    camera.move(1e-3);
  const vpHomogeneousMatrix expected = vpExponentialMap::direct(u, 1.0).inverse() * cMo0;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      EXPECT_NEAR(camera.cMo()[i][j], expected[i][j], 1e-12);
}

TEST(FreeCamera, OneStepIsViSPsExponentialMap)
{
  // FreeCamera::move writes the SE(3) exponential in closed form; vpExponentialMap::direct is the
  // reference. The rotation angle theta = |w| dt spans both sides of the series threshold (1e-2)
  // up to 1.5 rad; the two differ by rounding only, 1e-14 on entries of order 1.
  const vpHomogeneousMatrix cMo0 = Scenario::poseFromDegrees(0.05, -0.03, 0.65, 10, -15, 30);
  const double axis[3] = {0.48, -0.6, 0.64}; // unit
  for (double theta : {0.0, 1e-7, 1e-4, 9.99e-3, 1.001e-2, 0.3, 1.5}) {
    vpColVector u(6);
    u[0] = 0.2, u[1] = -0.1, u[2] = 0.3;
    for (unsigned int j = 0; j < 3; ++j)
      u[3 + j] = theta * axis[j] / 0.01;
    FreeCamera camera(cMo0);
    camera.setVelocity(u);
    camera.move(0.01);
    const vpHomogeneousMatrix expected = vpExponentialMap::direct(u, 0.01).inverse() * cMo0;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 4; ++j)
        EXPECT_NEAR(camera.cMo()[i][j], expected[i][j], 1e-14) << "theta = " << theta << ", entry " << i << j;
  }
}

TEST(FreeCamera, SaturationKeepsTheDirection)
{
  FreeCamera free(vpHomogeneousMatrix(0, 0, 0.5, 0, 0, 0));
  FreeCamera limited(vpHomogeneousMatrix(0, 0, 0.5, 0, 0, 0), 0.2, 0.5);
  vpColVector u(6, 0.0);
  u[0] = 0.4;  // twice the translation limit
  u[5] = -0.5; // at the rotation limit
  free.setVelocity(u);
  limited.setVelocity(u);
  EXPECT_DOUBLE_EQ(free.velocity()[0], 0.4) << "no limit unless configured";
  EXPECT_DOUBLE_EQ(limited.velocity()[0], 0.2);
  EXPECT_DOUBLE_EQ(limited.velocity()[5], -0.25) << "scaled with the rest, as vpRobot::saturateVelocities";
  EXPECT_THROW(limited.setVelocity(vpColVector(5, 0.0)), std::invalid_argument);
  EXPECT_THROW(FreeCamera(vpHomogeneousMatrix(), -1, 0), std::invalid_argument);
}
