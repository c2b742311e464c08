#include <gtest/gtest.h>

#include <visp3/visual_features/vpFeaturePoint.h>

#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

class InteractionMatrixTest : public ::testing::TestWithParam<unsigned int>
{
};

TEST_P(InteractionMatrixTest, MatchesVispFeaturePoint)
{
  Scene scene(4, GetParam());
  const vpColVector s = scene.s(), chi = scene.chi();
  const vpMatrix L = InteractionMatrix::compute(s, chi);
  for (unsigned int i = 0; i < 4; ++i) {
    vpFeaturePoint p;
    p.buildFrom(s[2 * i], s[2 * i + 1], 1 / chi[i]);
    const vpMatrix Lv = p.interaction();
    for (unsigned int r = 0; r < 2; ++r)
      for (unsigned int c = 0; c < 6; ++c)
        // ViSP divides by Z where we multiply by chi = 1/Z: equal up to a few ulps.
        EXPECT_NEAR(L[2 * i + r][c], Lv[r][c], 1e-12) << "point " << i << " row " << r << " col " << c;
  }
}

TEST_P(InteractionMatrixTest, TimesTwistIsTheImageVelocity)
{
  Scene scene(4, GetParam());
  const vpMatrix fd = centralDifference([&](double h) { return asColumn(scene.s(h)); }, kFdStep);
  EXPECT_LT(maxAbsDiff(fd, InteractionMatrix::compute(scene.s(), scene.chi()) * asColumn(scene.u)), kFdTol);
}

TEST_P(InteractionMatrixTest, DerivativeMatchesFiniteDifferencesAlongTheTrueMotion)
{
  Scene scene(4, GetParam());
  const vpColVector s = scene.s(), chi = scene.chi();
  const vpMatrix fd =
      centralDifference([&](double h) { return InteractionMatrix::compute(scene.s(h), scene.chi(h)); }, kFdStep);
  const vpMatrix Ld = InteractionMatrix::derivative(s, chi, SfmModel::sDot(s, chi, scene.u),
                                                    SfmModel::fu(s, chi, scene.u));
  EXPECT_LT(maxAbsDiff(fd, Ld), kFdTol);
}

INSTANTIATE_TEST_SUITE_P(RandomScenes, InteractionMatrixTest, ::testing::Range(1u, 9u));
