#include <gtest/gtest.h>

#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
vpColVector linearOnly(vpColVector u)
{
  u[3] = u[4] = u[5] = 0;
  return u;
}
vpColVector angularOnly(vpColVector u)
{
  u[0] = u[1] = u[2] = 0;
  return u;
}
} // namespace

class SfmModelTest : public ::testing::TestWithParam<unsigned int>
{
};

TEST_P(SfmModelTest, FmIsTheImageVelocityOfAPureRotation)
{
  Scene scene(4, GetParam());
  scene.u = angularOnly(scene.u);
  const vpMatrix fd = centralDifference([&](double h) { return asColumn(scene.s(h)); }, kFdStep);
  EXPECT_LT(maxAbsDiff(fd, asColumn(SfmModel::fm(scene.s(), scene.u))), kFdTol);
}

TEST_P(SfmModelTest, OmegaTransposeChiIsTheImageVelocityOfAPureTranslation)
{
  Scene scene(4, GetParam());
  scene.u = linearOnly(scene.u);
  const vpMatrix fd = centralDifference([&](double h) { return asColumn(scene.s(h)); }, kFdStep);
  const vpMatrix omegaTchi = SfmModel::omega(scene.s(), scene.u).t() * asColumn(scene.chi());
  EXPECT_LT(maxAbsDiff(fd, omegaTchi), kFdTol);
}

TEST_P(SfmModelTest, SDotIsTheImageVelocityOfAGeneralMotion)
{
  Scene scene(5, GetParam());
  const vpMatrix fd = centralDifference([&](double h) { return asColumn(scene.s(h)); }, kFdStep);
  EXPECT_LT(maxAbsDiff(fd, asColumn(SfmModel::sDot(scene.s(), scene.chi(), scene.u))), kFdTol);
}

TEST_P(SfmModelTest, FuIsTheInverseDepthVelocity)
{
  Scene scene(4, GetParam());
  const vpMatrix fd = centralDifference([&](double h) { return asColumn(scene.chi(h)); }, kFdStep);
  EXPECT_LT(maxAbsDiff(fd, asColumn(SfmModel::fu(scene.s(), scene.chi(), scene.u))), kFdTol);
}

TEST_P(SfmModelTest, SigmaSquaredAreTheEigenvaluesOfOmegaOmegaT)
{
  Scene scene(4, GetParam());
  const vpMatrix O = SfmModel::omega(scene.s(), scene.u);
  const vpMatrix OOt = O * O.t(); // diagonal: one row of Omega per point
  const vpColVector sigma2 = SfmModel::sigmaSquared(scene.s(), scene.u);
  for (unsigned int i = 0; i < 4; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      EXPECT_NEAR(OOt[i][j], i == j ? sigma2[i] : 0.0, 1e-14); // exact products of the same doubles
}

TEST_P(SfmModelTest, MeanSigmaSquaredGradientMatchesFiniteDifferences)
{
  Scene scene(4, GetParam());
  const vpColVector s = scene.s();
  const vpColVector grad = SfmModel::meanSigmaSquaredGradient(s, scene.u);
  const double h = 1e-6;
  for (unsigned int j = 0; j < 6; ++j) {
    vpColVector up = scene.u, um = scene.u;
    up[j] += h;
    um[j] -= h;
    const double fd = (SfmModel::meanSigmaSquared(s, up) - SfmModel::meanSigmaSquared(s, um)) / (2 * h);
    // sigma^2 is quadratic in u: the central difference is exact up to rounding, eps |sigma^2| / h ~ 1e-10.
    EXPECT_NEAR(grad[j], fd, 1e-8) << "component " << j;
  }
}

INSTANTIATE_TEST_SUITE_P(RandomScenes, SfmModelTest, ::testing::Range(1u, 9u));

TEST(SfmModel, RejectsInconsistentSizes)
{
  EXPECT_THROW(SfmModel::fm(vpColVector(3), vpColVector(6)), std::invalid_argument);
  EXPECT_THROW(SfmModel::fu(vpColVector(8), vpColVector(3), vpColVector(6)), std::invalid_argument);
  EXPECT_THROW(SfmModel::omega(vpColVector(8), vpColVector(5)), std::invalid_argument);
}
