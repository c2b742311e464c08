#include <gtest/gtest.h>

#include <visp_active/CaseSimulation.h>

using namespace visp_active;

TEST(CaseSimulation, NuDecreasesMonotonicallyAfterTheNormPhase)
{
  CaseSimulation sim(Scenario(), Case::Active);
  const CaseLog &log = sim.run();
  ASSERT_EQ(log.status, "completed") << log.message;
  size_t k = 0;
  while (k < log.size() && log.phase[k] == static_cast<int>(Phase::Norm))
    ++k;
  ASSERT_LT(k, log.size()) << "law (4) was never left";
  EXPECT_NEAR(log.t[k], log.tSwitch, 1e-12);
  EXPECT_FALSE(log.alignmentForced) << "alignment reached, not forced by the nu floor";
  for (size_t j = k + 1; j < log.size(); ++j)
    ASSERT_LE(log.nu[j], log.nu[j - 1]) << "nu increased at t = " << log.t[j];
}

TEST(CaseSimulation, LogsOneSamplePerStepWithTheFixedScheme)
{
  Scenario sc;
  sc.duration = 0.5;
  CaseSimulation sim(sc, Case::Truth);
  const CaseLog &log = sim.run();
  ASSERT_EQ(log.size(), 501u);
  EXPECT_EQ(log.u.size(), 6 * log.size());
  // u(0) = 0 and the first motion uses u_0: the second sample is still at the initial pose.
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_EQ(log.u[j], 0.0);
    EXPECT_DOUBLE_EQ(log.pose[6 + j], log.pose[j]);
  }
  EXPECT_EQ(log.zNorm[0], 0.0) << "case 4 uses the true chi";
}

TEST(CaseSimulation, PointBehindTheCameraEndsTheRunWithAStatus)
{
  Scenario sc;
  sc.kp = 400; // a wildly aggressive gain makes the camera overshoot through the target plane
  sc.kv = 1;
  sc.duration = 3;
  CaseSimulation sim(sc, Case::Constant);
  const CaseLog &log = sim.run();
  EXPECT_EQ(log.status, "point_behind_camera");
  EXPECT_NE(log.message.find("behind the camera"), std::string::npos) << log.message;
  EXPECT_LT(log.size(), sim.stepCount() + 1);
}

TEST(CaseSimulation, BareDampingAfterTheActivePhaseCanDivergeAlignmentDoesNot)
{
  // Why Scenario::alignWhenInactive defaults to true (see its doc): at this pose the idle null space
  // lets e swirl around s* once the active term is off, and the norm law (4) diverges.
  Scenario sc;
  sc.cMo = Scenario::poseFromDegrees(0.02, 0.05, 0.8, -20, 5, -30);
  CaseSimulation aligned(sc, Case::Active);
  EXPECT_EQ(aligned.run().status, "completed");
  sc.alignWhenInactive = false;
  CaseSimulation bare(sc, Case::Active);
  EXPECT_NE(bare.run().status, "completed");
}
