#include <gtest/gtest.h>

#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/NormTask.h>
#include <visp_active/core/SfmModel.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

namespace
{
/*! Norm task evaluated along the true motion of a scene, against a fixed s*. */
NormTask taskAt(const Scene &scene, const vpColVector &sStar, double h)
{
  vpColVector s, chi;
  scene.featuresAt(h, s, chi);
  const vpMatrix L = InteractionMatrix::compute(s, chi);
  const vpMatrix Ld = InteractionMatrix::derivative(s, chi, L * scene.u, SfmModel::fu(s, chi, scene.u));
  NormTask task(4, 4);
  task.update(s - sStar, L, Ld, scene.u);
  return task;
}

vpColVector goalFeatures(unsigned int n, unsigned int seed) { return Scene(n, seed + 50).s(); }
} // namespace

class NormTaskTest : public ::testing::TestWithParam<unsigned int>
{
};

TEST_P(NormTaskTest, ProjectorAnnihilatesJacobianAndHasRankFive)
{
  Scene scene(4, GetParam());
  const NormTask task = taskAt(scene, goalFeatures(4, GetParam()), 0);
  const vpMatrix P = task.projector();
  const vpRowVector JP = task.jacobian() * P;
  EXPECT_LT(JP.frobeniusNorm(), 1e-12 * task.jacobian().frobeniusNorm()); // rounding of one 6x6 product
  vpColVector sv;
  vpMatrix U = P, V;
  U.svd(sv, V);
  unsigned int rank = 0;
  for (unsigned int i = 0; i < sv.size(); ++i)
    rank += sv[i] > 1e-9 ? 1 : 0; // P is an orthogonal projector: singular values are 1 or 0 to rounding
  EXPECT_EQ(rank, 5u);
}

TEST_P(NormTaskTest, JacobianGivesTheNormVelocity)
{
  Scene scene(4, GetParam());
  const vpColVector sStar = goalFeatures(4, GetParam());
  const double fd = ((scene.s(kFdStep) - sStar).frobeniusNorm() - (scene.s(-kFdStep) - sStar).frobeniusNorm()) /
                    (2 * kFdStep);
  EXPECT_NEAR(taskAt(scene, sStar, 0).nuDot(), fd, kFdTol);
}

TEST_P(NormTaskTest, JacobianDerivativeMatchesFiniteDifferencesAlongTheTrueMotion)
{
  Scene scene(4, GetParam());
  const vpColVector sStar = goalFeatures(4, GetParam());
  const vpMatrix fd = centralDifference(
      [&](double h) {
        const vpRowVector J = taskAt(scene, sStar, h).jacobian();
        return vpMatrix(J);
      },
      kFdStep);
  EXPECT_LT(maxAbsDiff(fd, vpMatrix(taskAt(scene, sStar, 0).jacobianDerivative())), kFdTol / 0.05);
  // J' ~ 1/nu: the tolerance scales with 1/nu, nu >= 0.05 in these scenes.
}

TEST_P(NormTaskTest, MainTaskIsRealisedWhateverTheSecondaryTerm)
{
  // nu'' = J u' + J' u must be -kv nu' - kp nu for any r: the secondary term stays in the null space.
  Scene scene(4, GetParam());
  const NormTask task = taskAt(scene, goalFeatures(4, GetParam()), 0);
  vpColVector r(6);
  for (unsigned int j = 0; j < 6; ++j)
    r[j] = 10.0 * (j + 1) * (j % 2 ? -1 : 1);
  const vpColVector uDot = task.acceleration(r);
  const double nuDdot = task.jacobian() * uDot + task.jacobianDerivative() * scene.u;
  EXPECT_NEAR(nuDdot, -4 * task.nuDot() - 4 * task.nu(), 1e-10 * (1 + r.frobeniusNorm()));
}

INSTANTIATE_TEST_SUITE_P(RandomScenes, NormTaskTest, ::testing::Range(1u, 9u));

TEST(NormTask, SingularAtZeroError)
{
  NormTask task(4, 4);
  EXPECT_THROW(task.update(vpColVector(8, 0.0), vpMatrix(8, 6, 1.0), vpMatrix(8, 6), vpColVector(6)),
               std::domain_error);
  EXPECT_THROW(NormTask(0, 1), std::invalid_argument);
}
