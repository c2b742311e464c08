#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include <visp_active/ActiveServo.h>
#include <visp_active/CaseSimulation.h>
#include <visp_active/FreeCamera.h>

using namespace visp_active;

namespace
{
/*! s* and chi* of the default scenario. */
void desired(const Scenario &sc, vpColVector &sStar, vpColVector &chiStar) { sc.project(sc.cdMo, sStar, chiStar); }
} // namespace

TEST(ActiveServo, DrivenByHandItGivesCaseSimulationsRunBitForBit)
{
  // CaseSimulation has no control logic of its own: a hand-written loop sensor -> servo -> robot
  // must reproduce its log exactly (same operations in the same order).
  Scenario sc;
  sc.duration = 3;
  for (Case c : {Case::Active, Case::Observer, Case::Constant, Case::Truth}) {
    CaseSimulation sim(sc, c);
    const CaseLog &log = sim.run();
    vpColVector sStar, chiStar, s, chi;
    desired(sc, sStar, chiStar);
    ActiveServo servo(sStar, chiStar, caseLaw(c), caseDepthSource(c), sc);
    FreeCamera camera(sc.cMo);
    for (size_t k = 0; k < log.size(); ++k) {
      sc.project(camera.cMo(), s, chi);
      servo.setTrueDepths(chi);
      servo.update(s, k * sc.dt, camera.velocity());
      for (unsigned int j = 0; j < 6; ++j)
        ASSERT_EQ(log.u[6 * k + j], camera.velocity()[j]) << caseName(c) << " at step " << k;
      for (unsigned int i = 0; i < chi.size(); ++i)
        ASSERT_EQ(log.chiHat[chi.size() * k + i], servo.chiHat()[i]) << caseName(c) << " at step " << k;
      ASSERT_EQ(log.phase[k], static_cast<int>(servo.phase()));
      camera.move(sc.dt);
      camera.setVelocity(servo.command());
    }
  }
}

TEST(ActiveServo, CommandIsTheEulerStepOfTheAcceleration)
{
  Scenario sc;
  vpColVector sStar, chiStar, s, chi;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
  sc.project(sc.cMo, s, chi);
  vpColVector u(6);
  for (unsigned int j = 0; j < 6; ++j)
    u[j] = 0.01 * (j + 1);
  servo.update(s, 0, u);
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_DOUBLE_EQ(servo.command()[j], u[j] + sc.dt * servo.acceleration()[j]);
  EXPECT_EQ(servo.phase(), Phase::Norm);
  EXPECT_TRUE(servo.active()) << "the estimate starts poor: the optimisation is on";
  EXPECT_NEAR(servo.nu(), (s - sStar).frobeniusNorm(), 1e-15);
}

TEST(ActiveServo, FeaturePointsGiveTheSameDesiredFeaturesAndDepths)
{
  Scenario sc;
  vpColVector sStar, chiStar;
  desired(sc, sStar, chiStar);
  std::vector<vpFeaturePoint> points(4);
  for (unsigned int i = 0; i < 4; ++i) {
    vpPoint p(sc.points[i][0], sc.points[i][1], sc.points[i][2]);
    p.track(sc.cdMo);
    vpFeatureBuilder::create(points[i], p);
  }
  const ActiveServo servo(points, ControlLaw::Classical, DepthSource::Constant, sc);
  for (unsigned int i = 0; i < 8; ++i)
    EXPECT_NEAR(servo.desiredFeatures()[i], sStar[i], 1e-15);
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(servo.chiHat()[i], chiStar[i], 1e-12) << "chi* = 1 / Z of vpFeaturePoint";
}

TEST(ActiveServo, BrakesBeforeTheFirstMeasurementAndAfterTheTimeout)
{
  Scenario sc;
  vpColVector sStar, chiStar, s, chi;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Classical, DepthSource::Observer, sc);
  const vpColVector u(6, 0.1);
  servo.update(u); // nothing measured yet
  EXPECT_TRUE(servo.braking());
  EXPECT_FALSE(servo.targetLost());
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_DOUBLE_EQ(servo.acceleration()[j], -sc.brakeRate * u[j]);
  EXPECT_DOUBLE_EQ(servo.chiHat()[0], sc.chiHat0) << "chi_hat(0) before the observer starts";
  sc.project(sc.cMo, s, chi);
  servo.update(s, servo.periods() * sc.dt, u);
  EXPECT_FALSE(servo.braking());
  const unsigned int timeout = static_cast<unsigned int>(std::lround(sc.lostTimeout / sc.dt));
  for (unsigned int k = 0; k < timeout; ++k)
    servo.update(u);
  EXPECT_FALSE(servo.targetLost()) << "exactly lost_timeout without a measurement is still tracked";
  servo.update(u);
  EXPECT_TRUE(servo.targetLost());
  EXPECT_NEAR(servo.lostTime(), (timeout + 2) * sc.dt, 1e-12);
}

TEST(ActiveServo, RejectsWhatItCannotUse)
{
  Scenario sc;
  vpColVector sStar, chiStar;
  desired(sc, sStar, chiStar);
  EXPECT_THROW(ActiveServo(sStar, chiStar, ControlLaw::Active, DepthSource::Constant, sc), std::invalid_argument)
      << "the active term needs the observer";
  EXPECT_THROW(ActiveServo(sStar, vpColVector(), ControlLaw::Classical, DepthSource::Constant, sc),
               std::invalid_argument)
      << "chi* is needed for a constant depth";
  EXPECT_THROW(ActiveServo(vpColVector(4, 0.1), chiStar, ControlLaw::Classical, DepthSource::Observer, sc),
               std::invalid_argument)
      << "two points cannot constrain 6 DOF";
  ServoSettings bad = sc;
  bad.kp = -1;
  EXPECT_THROW(ActiveServo(sStar, chiStar, ControlLaw::Classical, DepthSource::Observer, bad),
               std::invalid_argument);
  ActiveServo truth(sStar, chiStar, ControlLaw::Classical, DepthSource::External, sc);
  EXPECT_THROW(truth.update(sStar, 0, vpColVector(6, 0.0)), std::logic_error) << "no true depths given";
  EXPECT_THROW(truth.update(vpColVector(6, 0.0), 0, vpColVector(6, 0.0)), std::invalid_argument);
  EXPECT_THROW(truth.update(vpColVector(5, 0.0)), std::invalid_argument);
}

TEST(ActiveServo, AMovedTargetRestartsTheObserverFromTheMeasurement)
{
  // After the move the innovation holds the features' jump, not depth information: the servo turns
  // the optimisation back on and restarts s_hat from the measurement (chi_hat kept), so the next
  // innovation is back to the size of one step's motion.
  Scenario sc;
  sc.displacement[0] = 0.03; // aside and away: nu jumps above nu_switch, the norm law resumes
  sc.displacement[2] = 0.1;
  sc.displacementTime = 6;
  CaseSimulation sim(sc, Case::Active);
  while (sim.servo().time() < 6 - 1.5 * sc.dt) // the last step before the move, at 5.999 s
    ASSERT_TRUE(sim.step());
  const vpColVector before = sim.servo().observer()->chiHat();
  ASSERT_FALSE(sim.servo().active());
  ASSERT_TRUE(sim.step()); // the step at which the target has moved
  EXPECT_TRUE(sim.servo().active());
  EXPECT_EQ(sim.servo().observer()->xi().frobeniusNorm(), 0.0) << "restarted at the measurement";
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(sim.servo().chiHat()[i], before[i], 1e-9) << "chi_hat is kept";
  ASSERT_TRUE(sim.step());
  EXPECT_LT(sim.servo().observer()->xi().frobeniusNorm(), 1e-4) << "against a 0.1 jump of the features";
}
