#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/robots/FreeCamera.h>
#include <visp_active/core/InteractionMatrix.h>

using namespace visp_active;

namespace
{
/*! s* and chi* of the default scenario. */
void desired(const Scenario &sc, vpColVector &sStar, vpColVector &chiStar) { sc.project(sc.cdMo, sStar, chiStar); }

/*! A user's closed loop of case 1: the default scenario's servo and the free camera at its initial
    pose; the loop measures (s, chi) and steps the camera by dt at the servo's command. */
struct CaseOneLoop {
  Scenario sc;
  vpColVector sStar, chiStar, s, chi;
  std::unique_ptr<ActiveServo> servo;
  FreeCamera camera{sc.cMo};
  CaseOneLoop()
  {
    desired(sc, sStar, chiStar);
    servo = std::make_unique<ActiveServo>(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
  }
  /*! The exact features at the camera's pose, into s (and chi). */
  const vpColVector &measure()
  {
    sc.project(camera.cMo(), s, chi);
    return s;
  }
  /*! The camera moved by dt, then given the servo's command. */
  void move()
  {
    camera.move(sc.dt);
    camera.setVelocity(servo->command());
  }
};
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

TEST(ActiveServo, ACameraWarmingUpBeforeItsFirstFrameIsWaitedForThenServoed)
{
  // 0.5 s of update(u) before the first frame (a camera warming up): the servo brakes and waits;
  // then a frame every period on the same clock, and the run converges as without the wait.
  CaseOneLoop loop;
  const Scenario &sc = loop.sc;
  const vpColVector &sStar = loop.sStar, &chiStar = loop.chiStar;
  ActiveServo &servo = *loop.servo;
  const unsigned int warmUp = 500, steps = warmUp + 10000;
  double nu0 = 0;
  for (unsigned int k = 0; k < steps; ++k) {
    if (k < warmUp) {
      servo.update(loop.camera.velocity());
      ASSERT_EQ(servo.status(), ServoStatus::Braking) << "period " << k << ": waiting, not lost";
    } else {
      servo.update(loop.measure(), k * sc.dt, loop.camera.velocity());
      nu0 = k == warmUp ? servo.nu() : nu0;
    }
    loop.move();
  }
  EXPECT_EQ(servo.status(), ServoStatus::Ok) << servo.message();
  // converged as simulation.converged_tolerance says of a run (nu_final <= 0.005 nu0)
  EXPECT_LT(servo.nu(), sc.convergedTolerance * nu0);

  ServoSettings bounded = sc;
  bounded.startupTimeout = 0.3; // a loop that gives up on a camera that never delivers
  ActiveServo waiting(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, bounded);
  for (unsigned int k = 0; k <= 300; ++k)
    waiting.update(vpColVector(6, 0.0));
  EXPECT_EQ(waiting.status(), ServoStatus::Braking) << "exactly startup_timeout without a frame is still waiting";
  waiting.update(vpColVector(6, 0.0));
  EXPECT_EQ(waiting.status(), ServoStatus::TargetLost);
  EXPECT_EQ(waiting.message(), "the target was never detected");
}

namespace
{
/*! A closed loop of the default scenario on the caller's clock: the free camera, a camera at
    \p rate frames/s whose frames reach the loop \p delay periods after their exposure, and the
    loop's time of period k from \p clock (s). Returns nu and chi_hat at every period (5 values). */
template <class Clock> std::vector<double> callersLoop(Clock clock, double rate, unsigned int delay, unsigned int steps)
{
  CaseOneLoop loop;
  ActiveServo &servo = *loop.servo;
  servo.setMeasurementPeriod(1 / rate);
  std::vector<vpColVector> frames(steps); // the features as exposed at each period
  std::vector<double> out;
  const double dt = loop.sc.dt;
  auto exposed = [&](unsigned int k) { return std::floor(k * dt * rate + 1e-9) > std::floor((k - 1.0) * dt * rate + 1e-9); };
  for (unsigned int k = 0; k < steps; ++k) {
    frames[k] = loop.measure();
    if (k >= delay && exposed(k - delay))
      servo.updateAt(clock(k), frames[k - delay], clock(k - delay), loop.camera.velocity());
    else
      servo.updateAt(clock(k), loop.camera.velocity());
    out.push_back(servo.nu());
    for (unsigned int i = 0; i < 4; ++i)
      out.push_back(servo.chiHat()[i]);
    loop.move();
  }
  return out;
}
} // namespace

TEST(ActiveServo, ALoopOnAnEpochClockRunsAsALoopFromZero)
{
  // A 30 Hz camera 33 ms late, the loop's times from vpTime::measureTimeSecond() (1.7e9 s) or
  // from 0: the same run. The epoch clock's readings round to 2.4e-7 s, which the stamp tolerance
  // absorbs (it does not grow with the clock: 1e-9 of 1.7e9 s would be 1.7 s, three periods of
  // this camera); the tolerance below is 1e-9 relative, the issue's: what is left is rounding.
  const double dt = Scenario().dt, epoch = 1.7e9;
  const unsigned int steps = 6000;
  const std::vector<double> fromZero = callersLoop([&](unsigned int k) { return k * dt; }, 30, 33, steps);
  const std::vector<double> onEpoch = callersLoop([&](unsigned int k) { return epoch + k * dt; }, 30, 33, steps);
  ASSERT_EQ(fromZero.size(), onEpoch.size());
  double worst = 0;
  for (size_t i = 0; i < fromZero.size(); ++i)
    if (std::isfinite(fromZero[i]))
      worst = std::max(worst, std::abs(onEpoch[i] - fromZero[i]) / std::abs(fromZero[i]));
    else
      ASSERT_FALSE(std::isfinite(onEpoch[i])) << "value " << i << ": nu before the first frame, in both";
  EXPECT_LE(worst, 1e-9);
  EXPECT_LT(fromZero[5 * (steps - 1)], 0.005 * fromZero[5 * 40]) << "the run converges (nu under 0.005 nu0)";
}

TEST(ActiveServo, ARefusedFirstPeriodOnTheCallersClockCostsNothing)
{
  // The first frame is refused (a tracker's NaN); the loop goes on with its clock: its next
  // now becomes the origin and every later frame, stamped on the same clock, is accepted.
  CaseOneLoop loop;
  const Scenario &sc = loop.sc;
  ActiveServo &servo = *loop.servo;
  FreeCamera &camera = loop.camera;
  const double start = 1.7e9;
  EXPECT_THROW(servo.updateAt(start, vpColVector(8, NAN), start, camera.velocity()), std::invalid_argument);
  EXPECT_EQ(servo.periods(), 0u);
  double nu0 = 0;
  for (unsigned int k = 1; k <= 10000; ++k) {
    const double now = start + k * sc.dt;
    ASSERT_NO_THROW(servo.updateAt(now, loop.measure(), now, camera.velocity())) << "period " << k;
    nu0 = k == 1 ? servo.nu() : nu0;
    loop.move();
  }
  EXPECT_EQ(servo.origin(), start + sc.dt);
  EXPECT_EQ(servo.time(), start + 10000 * sc.dt);
  EXPECT_EQ(servo.lastMeasurementTime(), servo.time());
  EXPECT_EQ(servo.status(), ServoStatus::Ok) << servo.message();
  EXPECT_LT(servo.nu(), sc.convergedTolerance * nu0);
  // one clock per servo: the periods' API is refused once the caller's clock runs it
  EXPECT_THROW(servo.update(camera.velocity()), std::invalid_argument);
  EXPECT_THROW(servo.updateAt(servo.time(), camera.velocity()), std::invalid_argument) << "now must advance";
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
  const Observer &obs = *sim.servo().observer();
  vpColVector before = obs.chiHat(); // carried over the next period: the Euler step of its derivative
  for (unsigned int i = 0; i < 4; ++i)
    before[i] += sc.dt * obs.chiHatDot()[i];
  ASSERT_FALSE(sim.servo().active());
  ASSERT_TRUE(sim.step()); // the step at which the target has moved
  EXPECT_TRUE(sim.servo().active());
  EXPECT_EQ(sim.servo().observer()->xi().frobeniusNorm(), 0.0) << "restarted at the measurement";
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(sim.servo().chiHat()[i], before[i], 1e-12) << "chi_hat is kept";
  ASSERT_TRUE(sim.step());
  EXPECT_LT(sim.servo().observer()->xi().frobeniusNorm(), 1e-4) << "against a 0.1 jump of the features";
}

namespace
{
/*! A fixed twist sequence (open loop) and the exact features of the default scenario's target
    seen from a free camera moved by it: what two servos can be fed identically. */
struct OpenLoop {
  Scenario sc;
  vpColVector sStar, chiStar;
  std::vector<vpColVector> s, u;
  explicit OpenLoop(unsigned int steps)
  {
    desired(sc, sStar, chiStar);
    FreeCamera camera(sc.cMo);
    vpColVector chi;
    for (unsigned int k = 0; k < steps; ++k) {
      vpColVector twist(6);
      for (unsigned int j = 0; j < 6; ++j)
        twist[j] = 0.05 * std::sin(0.01 * k + j);
      twist[0] += 0.1; // a lateral motion: the depth is observable
      camera.setVelocity(twist);
      vpColVector features;
      sc.project(camera.cMo(), features, chi);
      s.push_back(features);
      u.push_back(camera.velocity());
      camera.move(sc.dt);
    }
  }
};
} // namespace

TEST(ActiveServo, ALateMeasurementIsUsedAtItsStamp)
{
  // A frame exposed at step 50 arrives at step 83 (33 ms late). The servo that gets it late ends
  // at step 83 with the estimate of the servo that got it on time at step 50, predicted since:
  // the innovation is taken against the prediction at the stamp, then carried through the
  // twists executed since. Rounding only: the carried features are computed with the per-point
  // kernels, the on-time servo's with L u (1e-12 of quantities of order 1).
  OpenLoop loop(120);
  ActiveServo onTime(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, loop.sc);
  ActiveServo late(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, loop.sc);
  onTime.setMeasurementPeriod(1.0 / 30);
  late.setMeasurementPeriod(1.0 / 30);
  const double dt = loop.sc.dt;
  for (unsigned int k = 0; k <= 83; ++k) {
    if (k == 0) {
      onTime.update(loop.s[0], 0, loop.u[0]);
      late.update(loop.s[0], 0, loop.u[0]);
      continue;
    }
    if (k == 50)
      onTime.update(loop.s[50], 50 * dt, loop.u[k]);
    else
      onTime.update(loop.u[k]);
    if (k == 83)
      late.update(loop.s[50], 50 * dt, loop.u[k]);
    else
      late.update(loop.u[k]);
  }
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(late.chiHat()[i], onTime.chiHat()[i], 1e-12) << "point " << i;
  for (unsigned int r = 0; r < 8; ++r)
    EXPECT_NEAR(late.features()[r], onTime.features()[r], 1e-12) << "feature " << r;
  EXPECT_GT((late.chiHat() - vpColVector(4, loop.sc.chiHat0)).frobeniusNorm(), 1e-3)
      << "the frame moved the estimate";
  EXPECT_EQ(late.lastMeasurementTime(), 50 * dt);
}

TEST(ActiveServo, AStreamOfLateFramesFromTheFirstGivesTheOnTimeEstimate)
{
  // A 60 Hz camera whose frames all arrive 33 ms late, the first included (the observer then
  // starts at the first frame's stamp): after the last frame has arrived, the estimate is the one
  // of the same frames given on time. Several frames are on their way at once (33 ms > 17 ms), so
  // each replay passes through the corrections of the ones before. Rounding only, as above.
  OpenLoop loop(400);
  ActiveServo onTime(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, loop.sc);
  ActiveServo late(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, loop.sc);
  onTime.setMeasurementPeriod(1.0 / 60);
  late.setMeasurementPeriod(1.0 / 60);
  const double dt = loop.sc.dt;
  auto exposed = [](unsigned int k) { return k == 0 || std::floor(k * 60e-3 + 1e-9) > std::floor((k - 1) * 60e-3 + 1e-9); };
  const unsigned int last = 300;
  for (unsigned int k = 0; k <= last + 33; ++k) {
    if (exposed(k) && k <= last)
      onTime.update(loop.s[k], k * dt, loop.u[k]);
    else
      onTime.update(loop.u[k]);
    if (k >= 33 && exposed(k - 33) && k - 33 <= last)
      late.update(loop.s[k - 33], (k - 33) * dt, loop.u[k]);
    else
      late.update(loop.u[k]);
    ASSERT_EQ(late.status() == ServoStatus::Diverged, false) << late.message();
  }
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_NEAR(late.chiHat()[i], onTime.chiHat()[i], 1e-12) << "point " << i;
}

TEST(ActiveServo, StampsItCannotUseAreRefusedAndChangeNothing)
{
  OpenLoop loop(300);
  ActiveServo servo(loop.sStar, loop.chiStar, ControlLaw::Active, DepthSource::Observer, loop.sc);
  const double dt = loop.sc.dt;
  for (unsigned int k = 0; k < 200; ++k)
    servo.update(loop.s[k], k * dt, loop.u[k]);
  const vpColVector command = servo.command(), chiHat = servo.chiHat();
  const unsigned int periods = servo.periods();
  auto unchanged = [&] {
    EXPECT_EQ(servo.periods(), periods);
    for (unsigned int j = 0; j < 6; ++j)
      EXPECT_EQ(servo.command()[j], command[j]);
    for (unsigned int i = 0; i < 4; ++i)
      EXPECT_EQ(servo.chiHat()[i], chiHat[i]);
  };
  auto refusal = [&](double stamp) {
    try {
      servo.update(loop.s[200], stamp, loop.u[200]);
    } catch (const std::invalid_argument &err) {
      return std::string(err.what());
    }
    return std::string();
  };
  // now would be 0.2 s: a stamp after it, one not after the previous measurement (0.199 s), one
  // older than tracking.max_latency (0.1 s)
  EXPECT_NE(refusal(0.25).find("later than now (0.2 s"), std::string::npos) << refusal(0.25);
  unchanged();
  EXPECT_NE(refusal(0.199).find("not after the previous one's 0.199 s"), std::string::npos) << refusal(0.199);
  unchanged();
  ActiveServo quiet(loop.sStar, loop.chiStar, ControlLaw::Active, DepthSource::Observer, loop.sc);
  quiet.update(loop.s[0], 0, loop.u[0]);
  for (unsigned int k = 1; k < 150; ++k)
    quiet.update(loop.u[k]);
  EXPECT_THROW(quiet.update(loop.s[20], 20 * dt, loop.u[150]), std::invalid_argument) << "0.13 s late, 0.1 allowed";
  EXPECT_THROW(servo.update(loop.u[200], -1e-3), std::invalid_argument) << "a negative period";
  EXPECT_THROW(servo.update(loop.u[200], NAN), std::invalid_argument);
  vpColVector bad = loop.s[200];
  bad[3] = NAN;
  EXPECT_THROW(servo.update(bad, 0.2, loop.u[200]), std::invalid_argument);
  unchanged();
  servo.update(loop.s[200], 0.2, loop.u[200]);
  EXPECT_EQ(servo.periods(), periods + 1) << "a good call after the refusals goes through";
}

TEST(ActiveServo, TheClockIsTheSumOfThePeriodsAndTheObserverIntegratesOverEach)
{
  // Periods that jitter: time() is their sum, and the observer carries its estimate over each
  // (the same derivatives integrated by hand over the same periods give the same estimate).
  OpenLoop loop(400);
  ActiveServo servo(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, loop.sc);
  Observer byHand(loop.sc.alpha, loop.sc.d);
  double t = 0;
  for (unsigned int k = 0; k < 400; ++k) {
    const double h = loop.sc.dt * (1 + 0.3 * std::sin(1.7 * k)); // the period that elapsed before step k
    if (k == 0) {
      byHand.initialize(loop.s[0], vpColVector(4, loop.sc.chiHat0));
    } else {
      t += h;
      byHand.integrate(h);
    }
    servo.update(loop.s[k], t, loop.u[k], h);
    byHand.computeDerivatives(loop.s[k], loop.u[k]);
    ASSERT_NEAR(servo.time(), t, 1e-12);
    for (unsigned int i = 0; i < 4; ++i)
      ASSERT_EQ(servo.chiHat()[i], byHand.chiHat()[i]) << "step " << k;
  }
}

TEST(ActiveServo, DivergenceIsAStatusNotAnException)
{
  // An estimate beyond limits.max_inverse_depth and a command beyond limits.max_speed: update()
  // returns, the servo brakes (u' = -b u) and says why; it stays diverged.
  OpenLoop loop(2000);
  ServoSettings tight = loop.sc;
  tight.maxInverseDepth = 1.2; // the target is at 0.5 to 0.65 m: chi_hat must pass 1.5
  ActiveServo servo(loop.sStar, loop.chiStar, ControlLaw::Active, DepthSource::Observer, tight);
  unsigned int k = 0;
  for (; k < 1999 && servo.status() != ServoStatus::Diverged; ++k)
    EXPECT_NO_THROW(servo.update(loop.s[k], k * tight.dt, loop.u[k]));
  ASSERT_EQ(servo.status(), ServoStatus::Diverged);
  EXPECT_NE(servo.message().find("outside (0, 1.2] (limits.max_inverse_depth) at t = "), std::string::npos)
      << servo.message();
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_DOUBLE_EQ(servo.acceleration()[j], -tight.brakeRate * loop.u[k - 1][j]);
  servo.update(loop.s[k], k * tight.dt, loop.u[k]);
  EXPECT_EQ(servo.status(), ServoStatus::Diverged) << "for good";

  ServoSettings slow = loop.sc;
  slow.divergenceSpeed = 0.01;
  ActiveServo fast(loop.sStar, loop.chiStar, ControlLaw::Classical, DepthSource::Observer, slow);
  for (k = 0; k < 200 && fast.status() != ServoStatus::Diverged; ++k)
    fast.update(loop.s[k], k * slow.dt, loop.u[k]);
  EXPECT_NE(fast.message().find("is beyond limits.max_speed = 0.01"), std::string::npos) << fast.message();
  EXPECT_EQ(servoStatusName(fast.status()), "diverged");
}

TEST(ActiveServo, BeforeTheFirstMeasurementNuIsNotANumber)
{
  Scenario sc;
  vpColVector sStar, chiStar;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Classical, DepthSource::Observer, sc);
  servo.update(vpColVector(6, 0.0));
  EXPECT_TRUE(std::isnan(servo.nu())) << "a loop checking nu must not read success";
  EXPECT_EQ(servo.status(), ServoStatus::Braking);
}

TEST(ActiveServo, SpeedBoundsTakeTheNullSpacePartFirst)
{
  // control.max_translation_speed: the command's |v| stays within it; while the main task's part
  // alone fits, only the null-space part is cut, so J_nu u, nu's rate, is that of the unbounded
  // command: the main task is untouched.
  const double bound = 0.3;
  Scenario sc;
  sc.maxTranslationSpeed = bound;
  vpColVector sStar, chiStar, s, chi;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
  FreeCamera camera(sc.cMo);
  unsigned int cut = 0;
  for (unsigned int k = 0; k < 1500; ++k) {
    sc.project(camera.cMo(), s, chi);
    servo.update(s, k * sc.dt, camera.velocity());
    const vpColVector &c = servo.command();
    const double v = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    ASSERT_LE(v, bound * (1 + 1e-12)) << "step " << k;
    const vpColVector unbounded = camera.velocity() + servo.acceleration() * sc.dt;
    const double vu = std::sqrt(unbounded[0] * unbounded[0] + unbounded[1] * unbounded[1] + unbounded[2] * unbounded[2]);
    if (servo.phase() == Phase::Norm && vu > bound * (1 + 1e-9)) {
      ++cut;
      const vpMatrix L = InteractionMatrix::compute(servo.features(), servo.chiHat());
      const vpRowVector J = servo.error().t() * L / servo.nu();
      const double mainAlone = std::abs((J * unbounded) / J.sumSquare()) * std::sqrt(J[0] * J[0] + J[1] * J[1] + J[2] * J[2]);
      if (mainAlone < bound)
        EXPECT_NEAR(J * c, J * unbounded, 1e-12 * std::abs(J * unbounded) + 1e-15) << "step " << k;
    }
    camera.move(sc.dt);
    camera.setVelocity(c);
  }
  EXPECT_GT(cut, 50u) << "the bound was reached";
}

TEST(ActiveServo, MotionLimitsBoundTheRatesAndKeepMarginsFromFallingFast)
{
  // A rate row on v_x bounded at 0.05 m/s, and a margin m = 0.02 whose rate is -v_y (the limit
  // lies along +y): the command keeps |v_x| <= 0.05 and -v_y >= -limit_rate m, and pushes away in
  // the null space, k k_d limit_rate (band - m) G^T / |G|^2 added to r.
  Scenario sc;
  vpColVector sStar, chiStar, s, chi;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
  MotionLimits limits;
  limits.rates.resize(1, 6, true);
  limits.rates[0][0] = 1;
  limits.rateBound.resize(1);
  limits.rateBound[0] = 0.05;
  limits.marginRates.resize(1, 6, true);
  limits.marginRates[0][1] = -1;
  limits.margins.resize(1);
  limits.bands.resize(1);
  limits.bands[0] = 0.05;
  FreeCamera camera(sc.cMo);
  double margin = 0.02;
  for (unsigned int k = 0; k < 800; ++k) {
    limits.margins[0] = margin;
    servo.setMotionLimits(limits);
    sc.project(camera.cMo(), s, chi);
    servo.update(s, k * sc.dt, camera.velocity());
    const vpColVector &c = servo.command();
    ASSERT_LE(std::abs(c[0]), 0.05 * (1 + 1e-12)) << "step " << k;
    ASSERT_GE(-c[1], -sc.limitRate * margin * (1 + 1e-12) - 1e-15) << "step " << k;
    camera.move(sc.dt);
    camera.setVelocity(c);
    margin += -c[1] * sc.dt;
  }
  EXPECT_GT(margin, 0.0) << "never reached";
  MotionLimits bad = limits;
  bad.bands[0] = 0;
  EXPECT_THROW(servo.setMotionLimits(bad), std::invalid_argument);
  bad = limits;
  bad.rates.resize(2, 6);
  EXPECT_THROW(servo.setMotionLimits(bad), std::invalid_argument);
}

namespace
{
/*! A box on the camera twist, |u_j| <= bound_j, as MotionLimits rates. */
MotionLimits box(const double (&bound)[6])
{
  MotionLimits limits;
  limits.rates.eye(6);
  limits.rateBound.resize(6);
  for (unsigned int j = 0; j < 6; ++j)
    limits.rateBound[j] = bound[j];
  return limits;
}

/*! Case 1 of the default scenario on a free camera boxed by \p bound for \p steps periods; \p
    check(k, servo, u) after each update, u the twist executed over the period. */
template <class Check>
ActiveServo boxedRun(const double (&bound)[6], unsigned int steps, Check check)
{
  Scenario sc;
  vpColVector sStar, chiStar, s, chi;
  desired(sc, sStar, chiStar);
  ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
  FreeCamera camera(sc.cMo);
  for (unsigned int k = 0; k < steps; ++k) {
    servo.setMotionLimits(box(bound));
    sc.project(camera.cMo(), s, chi);
    servo.update(s, k * sc.dt, camera.velocity());
    check(k, servo, camera.velocity());
    camera.move(sc.dt);
    camera.setVelocity(servo.command());
  }
  return servo;
}

/*! J_nu at the servo's last period, from its features, estimates and error. */
vpRowVector normJacobian(const ActiveServo &servo)
{
  const vpMatrix L = InteractionMatrix::compute(servo.features(), servo.chiHat());
  return servo.error().t() * L / servo.nu();
}
} // namespace

TEST(ActiveServo, TheBoundedExcitationKeepsTheMainTaskAndEveryBound)
{
  // ExcitationMode::Bounded (the default) on a camera whose twist is boxed tighter than the orbit
  // asks: every command keeps the box, and while the main task alone fits in it, nu's commanded
  // rate J_nu c is the unbounded law's, J_nu (u + dt u'): the excitation gives way, never the main
  // task (TwistProjection's equality). Tolerance: the rounding of the 6 x 6 solves (1e-12 relative).
  ASSERT_EQ(Scenario().excitation, ExcitationMode::Bounded) << "the default";
  const double bound[6] = {0.15, 0.15, 0.3, 0.4, 0.4, 1.0}, dt = Scenario().dt;
  unsigned int projected = 0;
  const ActiveServo servo = boxedRun(bound, 1500, [&](unsigned int k, const ActiveServo &sv, const vpColVector &u) {
    const vpColVector &c = sv.command();
    for (unsigned int j = 0; j < 6; ++j)
      ASSERT_LE(std::abs(c[j]), bound[j] * (1 + 1e-12)) << "step " << k << ", component " << j;
    if (sv.phase() == Phase::Norm && sv.active()) {
      const vpRowVector J = normJacobian(sv);
      const vpColVector unbounded = u + sv.acceleration() * dt;
      EXPECT_NEAR(J * c, J * unbounded, 1e-12 * (1 + std::abs(J * unbounded))) << "step " << k;
      if ((unbounded - c).frobeniusNorm() > 1e-9)
        ++projected;
    }
  });
  EXPECT_GT(projected, 100u) << "the box bound the orbit";
  EXPECT_EQ(servo.excitationFallbacks(), 0u);
  EXPECT_GT(servo.boundedPeriods(), 100u);
}

TEST(ActiveServo, TheBoundedExcitationRunsAtTheLateralSpeedTheBoundsAllow)
{
  // Where the box binds, the excitation is bought where it excites: the projection gives up the
  // rotation and v_z before the lateral speed (its weights), so the lateral speed reaches what the
  // box lets an orbit along its direction reach (OrbitExcitation::reachableSpeed, within 10 %),
  // where scaling the whole twist would leave it a fraction of that.
  const double bound[6] = {0.15, 0.15, 0.3, 0.4, 0.4, 1.0};
  unsigned int checked = 0;
  boxedRun(bound, 400, [&](unsigned int k, const ActiveServo &sv, const vpColVector &) {
    const vpColVector &c = sv.command();
    if (k >= 300 && sv.active()) { // the orbit's speed reached (kOrbitRate 10 /s: 0.3 s)
      EXPECT_GE(std::hypot(c[0], c[1]), 0.9 * sv.orbit().reachableSpeed()) << "step " << k;
      ++checked;
    }
  });
  EXPECT_GT(checked, 50u);
}

TEST(ActiveServo, WhenTheMainTaskAloneBreaksABoundThePeriodFallsBackAndIsCounted)
{
  // A box too tight for the main task itself (v_z within 1 mm/s while the servo must approach):
  // the projection has no feasible point, so those periods are the gradient law's under the
  // bounds of bound() (the whole twist scaled), the status stays ok, and they are counted.
  const double bound[6] = {0.2, 0.2, 1e-3, 1, 1, 1};
  const ActiveServo servo = boxedRun(bound, 600, [&](unsigned int k, const ActiveServo &sv, const vpColVector &) {
    for (unsigned int j = 0; j < 6; ++j)
      ASSERT_LE(std::abs(sv.command()[j]), bound[j] * (1 + 1e-12)) << "step " << k << ", component " << j;
    ASSERT_EQ(sv.status(), ServoStatus::Ok);
  });
  EXPECT_GT(servo.excitationFallbacks(), 100u);
}

TEST(ActiveServo, BelowNuSwitchTheFreedDirectionsGiveWayFirst)
{
  // The target moved by 1 cm after convergence: nu stays below nu_switch, the estimate is poor
  // again, and law (3) regulates L's four dominant directions while the camera orbits in the two
  // weakest. With the twist boxed tighter than the orbit, in either excitation, the command's
  // part in the dominant directions is the unbounded law's: the orbit gives way, not the main
  // task (the whole twist scaled would slow it). Tolerance: the rounding of the eigenvectors
  // (1e-9 relative).
  for (ExcitationMode mode : {ExcitationMode::Bounded, ExcitationMode::Gradient}) {
    Scenario sc;
    sc.excitation = mode;
    sc.displacement[0] = 0.01;
    sc.displacementTime = 6;
    const double bound[6] = {0.05, 0.05, 0.2, 0.3, 0.3, 0.3};
    vpColVector sStar, chiStar, s, chi;
    desired(sc, sStar, chiStar);
    ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, sc);
    FreeCamera camera(sc.cMo);
    unsigned int orbiting = 0, bounded = 0;
    vpMatrix P, dominant;
    vpHomogeneousMatrix seen;
    for (unsigned int k = 0; k < 7500; ++k) {
      if (k >= 6000)
        servo.setMotionLimits(box(bound));
      sc.seenFrom(camera.cMo(), k * sc.dt, seen);
      sc.project(seen, s, chi);
      servo.update(s, k * sc.dt, camera.velocity());
      const vpColVector &c = servo.command();
      if (k >= 6000 && servo.phase() == Phase::Classical && servo.active()) {
        ++orbiting;
        const vpMatrix L = InteractionMatrix::compute(servo.features(), servo.chiHat());
        SecondOrderIbvs::freedProjector(L, 2, P, dominant);
        const vpColVector unbounded = camera.velocity() + servo.acceleration() * sc.dt;
        const vpColVector mainC = dominant * c, mainU = dominant * unbounded;
        for (unsigned int i = 0; i < 4; ++i)
          EXPECT_NEAR(mainC[i], mainU[i], 1e-9 * (1 + mainU.frobeniusNorm())) << excitationModeName(mode) << " step " << k;
        if ((unbounded - c).frobeniusNorm() > 1e-9)
          ++bounded;
      }
      camera.move(sc.dt);
      camera.setVelocity(c);
    }
    EXPECT_GT(orbiting, 50u) << excitationModeName(mode) << ": the orbit ran below nu_switch";
    EXPECT_GT(bounded, 20u) << excitationModeName(mode) << ": the box bound it";
  }
}
