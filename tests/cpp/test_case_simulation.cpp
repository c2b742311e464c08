#include <gtest/gtest.h>

#include <cmath>

#include <visp_active/core/AlignmentTask.h>
#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/core/InteractionMatrix.h>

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
  sc.displacement[2] = -0.8; // at 0.5 s the target jumps 0.8 m towards the camera, past it
  sc.displacementTime = 0.5;
  CaseSimulation sim(sc, Case::Constant);
  const CaseLog &log = sim.run();
  EXPECT_EQ(log.status, "point_behind_camera");
  EXPECT_NE(log.message.find("behind the camera at t = 0.5"), std::string::npos) << log.message;
  EXPECT_EQ(log.size(), 500u) << "everything before is logged";
}

TEST(CaseSimulation, NumericalBlowUpEndsDiverged)
{
  // A wildly aggressive gain: the twist grows without bound within half a second.
  Scenario sc;
  sc.kp = 400;
  sc.kv = 1;
  sc.duration = 3;
  CaseSimulation sim(sc, Case::Constant);
  const CaseLog &log = sim.run();
  EXPECT_EQ(log.status, "diverged") << log.message;
  EXPECT_LT(log.t.back(), 1.0);
}

TEST(CaseSimulation, SwirlOutrunningExplicitEulerIsWhatTheLimiterStops)
{
  // Why ServoSettings::swirlLimit exists. With the norm law's null space idle (alignWhenInactive
  // false) e swirls about s*; at this pose the swirl grows past sqrt(2 k k_d / dt) and the camera
  // diverges at dt = 1 ms. It is the discretisation, not the law: at dt = 0.2 ms the same run
  // completes. The limiter hands the swirl to the alignment law and the 1 ms run completes; so
  // does the swirl penalty of the cost alone (active.k_e), which keeps e from turning that fast.
  Scenario sc;
  sc.excitation = ExcitationMode::Gradient; // the limiter is the gradient law's stabiliser
  sc.cMo = Scenario::poseFromDegrees(0.02, 0.05, 0.8, -20, 5, -30);
  sc.alignWhenInactive = false;
  sc.swirlLimit = 0;
  CaseSimulation penalised(sc, Case::Active);
  EXPECT_EQ(penalised.run().status, "completed") << penalised.log().message;
  sc.kE = 0;
  CaseSimulation unlimited(sc, Case::Active);
  EXPECT_NE(unlimited.run().status, "completed");
  sc.dt = 2e-4;
  CaseSimulation fine(sc, Case::Active);
  EXPECT_EQ(fine.run().status, "completed") << fine.log().message;
  sc.dt = 1e-3;
  sc.swirlLimit = 20;
  CaseSimulation limited(sc, Case::Active);
  const CaseLog &log = limited.run();
  EXPECT_EQ(log.status, "completed") << log.message;
  EXPECT_LT(log.nu.back(), 1e-4 * log.nu.front());
}

TEST(CaseSimulation, AlignmentPhaseRunsAndEndsOnItsBetaTest)
{
  // The default scenario with the gradient excitation, whose null space leaves e' free to turn:
  // law (4) is left when the optimisation ends, the alignment phase runs, and law (3) takes over
  // on |e_perp| <= (rho + beta) |e'|, which failed the step before. (The bounded excitation holds
  // e' along e in the norm phase already: its alignment phase is short.)
  Scenario sc;
  sc.excitation = ExcitationMode::Gradient;
  CaseSimulation sim(sc, Case::Active);
  const CaseLog &log = sim.run();
  ASSERT_EQ(log.status, "completed");
  ASSERT_FALSE(log.alignmentForced);
  EXPECT_GT(log.tClassical - log.tSwitch, 0.1) << "the alignment phase lasts";
  size_t k = 0;
  while (log.phase[k] != static_cast<int>(Phase::Classical))
    ++k;
  auto test = [&](size_t j) {
    const vpColVector s(std::vector<double>(log.s.begin() + 8 * j, log.s.begin() + 8 * j + 8));
    const vpColVector chi(std::vector<double>(log.chiHat.begin() + 4 * j, log.chiHat.begin() + 4 * j + 4));
    const vpColVector u(std::vector<double>(log.u.begin() + 6 * j, log.u.begin() + 6 * j + 6));
    const vpColVector e = s - sim.desiredFeatures(), eDot = InteractionMatrix::compute(s, chi) * u;
    const double beta = SwitchingPhases::unreachableFraction(e, InteractionMatrix::compute(s, chi));
    EXPECT_GT(beta, 0.01) << "2N > 6: e is not in the range of L, the plain rho test could not pass";
    return AlignmentTask::perpendicularError(e, eDot).frobeniusNorm() <= (sc.alignRatio + beta) * eDot.frobeniusNorm();
  };
  EXPECT_TRUE(test(k));
  EXPECT_FALSE(test(k - 1));
}

TEST(CaseSimulation, PureRotationAboutTheOpticalAxisIsSeeded)
{
  // Symmetric pose: without the seed the gradient ascent never leaves v_lateral = 0 and the
  // estimate barely moves while law (4) runs (the orbits of law (3) then excite it, below
  // nu_switch); with it the observer converges within the norm phase.
  Scenario sc;
  sc.excitation = ExcitationMode::Gradient;
  sc.cMo = Scenario::poseFromDegrees(0, 0, 0.6, 0, 0, 45);
  sc.seed = 0;
  CaseSimulation stuck(sc, Case::Active);
  const CaseLog &a = stuck.run();
  const size_t switched = static_cast<size_t>(std::lround(a.tSwitch / sc.dt));
  EXPECT_GT(a.zNorm[switched], 0.5 * a.zNorm.front());
  sc.seed = 0.1;
  CaseSimulation seeded(sc, Case::Active);
  const CaseLog &b = seeded.run();
  EXPECT_LT(b.zNorm[static_cast<size_t>(std::lround(b.tSwitch / sc.dt))], 1e-2 * b.zNorm.front());
  EXPECT_EQ(b.status, "completed");
}

TEST(CaseSimulation, DisplacedTargetMovesTheTruthAndTurnsTheOptimisationBackOn)
{
  // 3 cm aside and 10 cm away: nu jumps to about 0.1, above nu_switch, where the norm law resumes.
  Scenario sc;
  sc.displacement[0] = 0.03;
  sc.displacement[2] = 0.1;
  sc.displacementTime = 6;
  CaseSimulation sim(sc, Case::Active);
  const CaseLog &log = sim.run();
  const size_t k = static_cast<size_t>(std::lround(6 / sc.dt));
  // near the goal (Z = 0.5 m, to the servo's residual 1e-3), then each point 0.1 m deeper, less the
  // camera's own approach v_z dt over that step; its rotation moves a point's depth by at most
  // |w| dt 0.1 m, and its residual tilt (under 1e-3 rad) turns the 3 cm aside into at most 3e-5 m
  EXPECT_NEAR(log.chi[4 * (k - 1)], 2.0, 1e-3);
  const double vz = log.u[6 * (k - 1) + 2], w = std::hypot(log.u[6 * (k - 1) + 3], log.u[6 * (k - 1) + 4]);
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(1 / log.chi[4 * k + i] - 1 / log.chi[4 * (k - 1) + i], 0.1 - vz * sc.dt, w * sc.dt * 0.1 + 3e-5);
  EXPECT_GT(log.nu[k], sc.nuSwitch);
  EXPECT_EQ(log.active[k - 1], 0);
  size_t on = k;
  while (on < log.size() && !log.active[on])
    ++on;
  EXPECT_LE(log.t[on] - 6, 0.2) << "the innovation shows the moved target";
}

TEST(CaseSimulation, ALateCameraDeliversEachFrameAfterItsLatencyStampedAtItsExposure)
{
  // 30 Hz, 20 ms late: the first frame (exposed at 0) reaches the servo at 20 ms, and each frame
  // carries its exposure time; before the first, the servo brakes.
  Scenario sc;
  sc.duration = 0.3;
  sc.cameraLatency = 0.02;
  auto sensor = std::make_shared<GeometricSensor>(sc, 30);
  CaseSimulation sim(sc, Case::Observer, sensor);
  const CaseLog &log = sim.run();
  ASSERT_EQ(log.status, "completed") << log.message;
  std::vector<double> arrivals;
  for (size_t k = 0; k < log.size(); ++k)
    if (log.frame[k])
      arrivals.push_back(log.t[k]);
  ASSERT_GE(arrivals.size(), 9u);
  for (size_t f = 0; f < arrivals.size(); ++f) {
    const double exposure = std::ceil(f * 1000.0 / 30 - 1e-9) * 1e-3; // the first step at or after f / 30 s
    EXPECT_NEAR(arrivals[f], exposure + 0.02, 1e-12) << "frame " << f;
  }
  EXPECT_NEAR(sim.servo().lastMeasurementTime(), arrivals.back() - 0.02, 1e-12);
  EXPECT_TRUE(std::isnan(log.nu[0])) << "nothing measured before the first arrival";
  Scenario tooLate = sc;
  tooLate.maxLatency = 0.01;
  EXPECT_THROW(CaseSimulation(tooLate, Case::Observer, sensor), std::invalid_argument);
}

TEST(CaseSimulation, TheScenariosGeometricRateIsTheDefaultSensorsRate)
{
  // camera.geometric_rate: the default sensor samples the exact features at that rate, as a
  // GeometricSensor given the rate does; 0 (the default) is a measurement every period.
  Scenario sc;
  sc.duration = 1;
  Scenario at30 = sc;
  at30.geometricRate = 30;
  const CaseLog keyed = CaseSimulation(at30, Case::Active).run();
  const CaseLog given = CaseSimulation(sc, Case::Active, std::make_shared<GeometricSensor>(sc, 30)).run();
  const CaseLog every = CaseSimulation(sc, Case::Active).run();
  ASSERT_EQ(keyed.size(), given.size());
  unsigned int frames = 0;
  for (size_t k = 0; k < keyed.size(); ++k) {
    ASSERT_EQ(keyed.nu[k], given.nu[k]) << "step " << k;
    frames += keyed.frame[k];
  }
  EXPECT_EQ(frames, 31u) << "a frame every 1/30 s of the 1 s run, at 0 and at 1 s included";
  EXPECT_NE(every.nu.back(), keyed.nu.back());
  for (double bad : {-1.0, 1001.0, std::nan("")}) {
    Scenario refused = sc;
    refused.geometricRate = bad;
    EXPECT_THROW(refused.validate(), std::invalid_argument) << bad;
  }
}

TEST(CaseSimulation, APeriodThatJittersIsDrawnInItsBandAndTheClockSumsThePeriods)
{
  Scenario sc;
  sc.duration = 1;
  sc.periodJitter = 0.2;
  CaseSimulation sim(sc, Case::Active);
  const CaseLog &log = sim.run();
  ASSERT_EQ(log.status, "completed") << log.message;
  ASSERT_EQ(log.size(), 1001u) << "duration / dt periods, whatever their length";
  double shortest = 1, longest = 0;
  for (size_t k = 1; k < log.size(); ++k) {
    shortest = std::min(shortest, log.t[k] - log.t[k - 1]);
    longest = std::max(longest, log.t[k] - log.t[k - 1]);
  }
  EXPECT_GE(shortest, 0.8 * sc.dt - 1e-12);
  EXPECT_LE(longest, 1.2 * sc.dt + 1e-12);
  EXPECT_LT(shortest, 0.82 * sc.dt) << "the band is used";
  EXPECT_GT(longest, 1.18 * sc.dt);
  EXPECT_NEAR(sim.servo().time(), log.t.back(), 1e-12);
  sc.simulationSeed = 2;
  CaseSimulation other(sc, Case::Active);
  EXPECT_NE(other.run().t[10], log.t[10]) << "another seed, other periods";
}

TEST(CaseSimulation, AnUnreachableInitialPoseEndsTheCaseWithThatStatus)
{
  Scenario sc;
  sc.robot.kind = RobotKind::Viper850;
  sc.cMo = Scenario::poseFromDegrees(0, 0, 2.5, 0, 0, 0);
  ASSERT_NO_THROW(sc.validate()) << "not an error of the scenario";
  CaseSimulation sim(sc, Case::Active);
  EXPECT_FALSE(sim.step());
  EXPECT_EQ(sim.log().status, "unreachable");
  EXPECT_NE(sim.log().message.find("cannot reach"), std::string::npos) << sim.log().message;
  EXPECT_EQ(sim.robot(), nullptr);
}

TEST(CaseSimulation, ARunAskedToStopStopsThereAndResumesToTheSameLog)
{
  // run(keepGoing) asks every `every` steps; false stops it (resumable), and the run resumed gives
  // the log of an uninterrupted run, step for step.
  Scenario sc;
  sc.duration = 1;
  CaseSimulation whole(sc, Case::Active);
  whole.run();
  CaseSimulation asked(sc, Case::Active);
  unsigned int questions = 0;
  EXPECT_FALSE(asked.run([&] { return ++questions < 3; }, 100));
  EXPECT_EQ(asked.log().size(), 300u) << "stopped at the third question";
  EXPECT_TRUE(asked.run([] { return true; }, 100));
  ASSERT_EQ(asked.log().size(), whole.log().size());
  for (size_t k = 0; k < whole.log().u.size(); ++k)
    ASSERT_EQ(asked.log().u[k], whole.log().u[k]) << k;
  EXPECT_THROW(CaseSimulation(sc, Case::Active).run([] { return true; }, 0), std::invalid_argument);
}

TEST(CaseSimulation, ASensorMadeForAnotherTargetIsRefusedAtItsFirstMeasurement)
{
  // A sensor measuring 5 points in a 4-point scenario would be read past its end: refused, naming both.
  Scenario sc, five;
  five.points.resize(5, 3);
  for (unsigned int i = 0; i < 5; ++i) {
    five.points[i][0] = 0.03 * std::cos(1.2 * i);
    five.points[i][1] = 0.03 * std::sin(1.2 * i);
  }
  CaseSimulation sim(sc, Case::Active, std::make_shared<GeometricSensor>(five));
  try {
    sim.step();
    FAIL() << "accepted a 5-point sensor";
  } catch (const std::invalid_argument &err) {
    EXPECT_NE(std::string(err.what()).find("measured 5 points, the scenario has 4"), std::string::npos) << err.what();
  }
}
