// SequenceReplay: a run recorded by CaseSimulation (SequenceRecorder) and replayed in open loop
// gives the closed loop's estimates and commands.
#include <gtest/gtest.h>

#include "RecordingHeader.h"
#include "TempFolder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/vision/ImageSensor.h>
#include <visp_active/vision/SequenceReplay.h>

using namespace visp_active;
using visp_active_test::freshFolder;
using visp_active_test::headerOf;
namespace fs = std::filesystem;

namespace
{
// The largest |a - b| over a series of \p width columns, relative to the largest |b| of each column:
// the size of a difference against the size of what is compared (a command passes through 0).
double relativeDifference(const std::vector<double> &a, const std::vector<double> &b, size_t width, size_t offsetB = 0)
{
  double worst = 0;
  for (size_t c = 0; c < width; ++c) {
    double scale = 0, diff = 0;
    for (size_t k = 0; k * width + c < a.size() && (k + offsetB) * width + c < b.size(); ++k) {
      scale = std::max(scale, std::abs(b[(k + offsetB) * width + c]));
      diff = std::max(diff, std::abs(a[k * width + c] - b[(k + offsetB) * width + c]));
    }
    worst = std::max(worst, scale > 0 ? diff / scale : diff);
  }
  return worst;
}

ImageSettings imageSettings(double rate)
{
  ImageSettings settings;
  settings.texture = std::string(VISP_ACTIVE_DATA_DIR) + "/tag36h11_0.png";
  settings.rate = rate;
  return settings;
}
} // namespace

TEST(SequenceReplay, AGeometricRunWithJitterAndLatencyReplaysToItsEstimatesAndCommands)
{
  Scenario sc;
  sc.duration = 2;
  sc.periodJitter = 0.3;   // periods of 0.7 to 1.3 ms
  sc.cameraLatency = 0.033; // every frame 33 ms late
  const fs::path dir = freshFolder("test_replay", "geometric");
  auto recorder = std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 0));
  CaseSimulation sim(sc, Case::Active, nullptr, nullptr, recorder);
  const CaseLog &closed = sim.run();
  ASSERT_EQ(closed.status, "completed") << closed.message;
  EXPECT_FALSE(recorder->isOpen()) << "closed when the run ended";

  const Sequence sequence = recorder->sequence();
  ASSERT_EQ(sequence.periodCount(), closed.size());
  SequenceReplay replay(sequence, sc);
  const ReplayLog &open = replay.run();
  ASSERT_EQ(open.size(), closed.size());
  EXPECT_EQ(open.framesDelivered, static_cast<unsigned int>(std::count(closed.frame.begin(), closed.frame.end(), 1)));
  EXPECT_EQ(open.frame, closed.frame) << "each frame delivered at the period the closed loop delivered it";
  EXPECT_EQ(open.phase, closed.phase);
  EXPECT_EQ(open.active, closed.active);
  // 1e-12: the corners go through pixels (x = (u - u0) / px rounds once), the rest is the same doubles
  const double chiHat = relativeDifference(open.chiHat, closed.chiHat, 4),
               command = relativeDifference(open.command, closed.u, 6, 1); // command k: the twist executed at k + 1
  std::cout << "geometric round trip: chi_hat " << chiHat << ", commands " << command << " relative\n";
  EXPECT_LT(chiHat, 1e-12);
  EXPECT_LT(command, 1e-12);
  EXPECT_LT(relativeDifference(open.chi, closed.chi, 4), 1e-12) << "the truth, from poses.csv";
  EXPECT_EQ(open.status, "ok");
}

TEST(SequenceReplay, ARecordingCarriesTheSettingsItRanWithSoItsReplayNeedsNone)
{
  // A loop with the servo's own speed bounds, a camera 33 ms late at 30 Hz and periods that jitter:
  // read back from its folder and replayed with no settings given, the commands are the loop's;
  // with the defaults instead (what a replay had before the recordings carried their settings)
  // they are not.
  Scenario sc;
  sc.duration = 2;
  sc.periodJitter = 0.2;
  sc.cameraLatency = 0.033;
  sc.maxTranslationSpeed = 0.05; // m/s: the bound is reached in the active phase
  sc.kp = 3;
  sc.alpha = 300;
  const fs::path dir = freshFolder("test_replay", "settings");
  auto recorder = std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 30));
  CaseSimulation sim(sc, Case::Active, std::make_shared<GeometricSensor>(sc, 30), nullptr, recorder);
  const CaseLog &closed = sim.run();
  ASSERT_EQ(closed.status, "completed") << closed.message;
  const Sequence loaded = Sequence::load(dir.string());
  ASSERT_TRUE(loaded.servo.has_value()) << "sequence.toml's [servo]";
  const auto written = sc.keyValues(), read = loaded.servo->keyValues();
  ASSERT_EQ(written.size(), read.size());
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(read[i].first, written[i].first);
    EXPECT_EQ(read[i].second.number, written[i].second.number) << read[i].first;
    EXPECT_EQ(read[i].second.flag, written[i].second.flag) << read[i].first;
    EXPECT_EQ(read[i].second.name, written[i].second.name) << read[i].first;
  }
  SequenceReplay replay(loaded);
  const ReplayLog &open = replay.run();
  ASSERT_EQ(open.size(), closed.size());
  // the settings it carries are the run's: the same replay as with the run's settings given, bit for bit
  SequenceReplay given(loaded, sc);
  EXPECT_EQ(given.run().command, open.command);
  // against the closed loop, 1e-12 m/s (rad/s): the corners go through pixels (x = (u - u0) / px
  // rounds once, 1e-16 of x), which the bounded law's pseudo-inverse carries to about 1e-13 of a
  // command (the same with the recorder's sequence in memory: the pixels, not the files)
  double worst = 0;
  for (size_t k = 0; k + 1 < open.size(); ++k)
    for (size_t j = 0; j < 6; ++j)
      worst = std::max(worst, std::abs(open.command[6 * k + j] - closed.u[6 * (k + 1) + j]));
  std::cout << "bounded loop round trip: commands " << worst << " apart at most (m/s, rad/s)\n";
  EXPECT_LT(worst, 1e-12);
  SequenceReplay defaults(loaded, ServoSettings());
  EXPECT_GT(relativeDifference(defaults.run().command, closed.u, 6, 1), 1e-3) << "another servo, other commands";
  // a recorder whose settings are not the run's is refused: its replay would run another servo
  Scenario other = sc;
  other.kp = 4;
  auto wrong = std::make_shared<SequenceRecorder>(freshFolder("test_replay", "other").string(), headerOf(other, 30));
  EXPECT_THROW(CaseSimulation(sc, Case::Active, std::make_shared<GeometricSensor>(sc, 30), nullptr, wrong),
               std::invalid_argument);
}

TEST(SequenceReplay, AnImageRunAt30HzReplaysItsImagesToTheSameEstimates)
{
  Scenario sc;
  sc.duration = 1.5;
  sc.cameraLatency = 0.033;
  ImageSettings settings = imageSettings(30);
  settings.faults.noiseSigma = 2;
  settings.dropRate = 0.1; // a few frames lost: not in the recording
  settings.faults.seed = 5; // (seed 1 drops none of the first 75 frames)
  auto sensor = std::make_shared<ImageSensor>(settings, sc.camera, sc.points);
  const fs::path dir = freshFolder("test_replay", "image");
  auto recorder =
      std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 30), SequenceRecorder::Frames::Images);
  CaseSimulation sim(sc, Case::Active, sensor, nullptr, recorder);
  const CaseLog &closed = sim.run();
  ASSERT_EQ(closed.status, "completed") << closed.message;
  const Sequence sequence = recorder->sequence();
  ASSERT_GT(sensor->frames(), sequence.frameCount()) << "the dropped frames are not recorded";
  EXPECT_EQ(sequence.frameCount(), sensor->detections()) << "every frame recorded was detected";

  SequenceReplay replay(sequence, sc);
  const ReplayLog &open = replay.run();
  ASSERT_EQ(open.size(), closed.size());
  EXPECT_EQ(replay.tracker()->windowDetections(), sensor->windowDetections()) << "the same windows searched";
  EXPECT_EQ(open.frame, closed.frame);
  // 1e-9: the bound; the detector is deterministic and PNG lossless, so it is exact here
  const double chiHat = relativeDifference(open.chiHat, closed.chiHat, 4),
               command = relativeDifference(open.command, closed.u, 6, 1);
  std::cout << "image round trip: chi_hat " << chiHat << ", commands " << command << " relative\n";
  EXPECT_LT(chiHat, 1e-9);
  EXPECT_LT(command, 1e-9);
}

TEST(SequenceReplay, AnArmsRecordingReplaysToItsCommandsWithTheLimitsItWasGiven)
{
  // A Viper 850 run: limits.csv holds the joint-speed and joint-limit rows the servo was given at
  // each period, so that its replay (from the folder, no settings given) gives the arm's commands;
  // without them, those of a robot without limits.
  Scenario sc;
  sc.duration = 1;
  sc.robot.kind = RobotKind::Viper850;
  const fs::path dir = freshFolder("test_replay", "viper850");
  auto recorder = std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 0));
  CaseSimulation sim(sc, Case::Active, nullptr, nullptr, recorder);
  std::vector<double> commands; // the servo's, before the arm's own saturation makes them the executed twist
  bool more = true;
  while (more) {
    more = sim.step();
    commands.insert(commands.end(), sim.servo().command().data, sim.servo().command().data + 6);
  }
  const CaseLog &closed = sim.log();
  ASSERT_EQ(closed.status, "completed") << closed.message;
  Sequence loaded = Sequence::load(dir.string());
  ASSERT_EQ(loaded.limits.size(), loaded.periodCount());
  EXPECT_EQ(loaded.limits[0].rates.getRows(), 6u) << "a row per joint";
  SequenceReplay replay(loaded);
  const ReplayLog &open = replay.run();
  EXPECT_LT(relativeDifference(open.chiHat, closed.chiHat, 4), 1e-12) << "the observer sees the executed twists";
  EXPECT_EQ(open.phase, closed.phase);
  // 1e-12 m/s (rad/s): the corners go through pixels (x = (u - u0) / px rounds once)
  ASSERT_EQ(open.command.size(), commands.size());
  double worst = 0;
  for (size_t i = 0; i < commands.size(); ++i)
    worst = std::max(worst, std::abs(open.command[i] - commands[i]));
  std::cout << "arm round trip: commands " << worst << " apart at most (m/s, rad/s)\n";
  EXPECT_LT(worst, 1e-12);
  loaded.limits.clear();
  SequenceReplay unbounded(loaded);
  EXPECT_GT(relativeDifference(unbounded.run().command, commands, 6), 1e-6) << "the limits shape the commands";
}

TEST(SequenceReplay, RefusesWhatTheSequenceCannotGive)
{
  Scenario sc;
  Sequence q = headerOf(sc, 0);
  q.periodStamp = vpColVector({0.0, 0.001});
  q.period = vpColVector(2, 0.001);
  q.twist = vpMatrix(2, 6, 0.0);
  q.frameStamp = q.frameArrival = vpColVector(1, 0.0);
  q.frameCorners = vpMatrix(1, 8, 320.0);
  EXPECT_THROW(SequenceReplay(q, sc, ControlLaw::Classical, DepthSource::External), std::invalid_argument)
      << "the truth needs poses.csv";
  ServoSettings oracle = sc;
  oracle.activation = ActivationCriterion::Mode::Oracle;
  EXPECT_THROW(SequenceReplay(q, oracle), std::invalid_argument);
  q.desiredDepths = vpColVector();
  EXPECT_THROW(SequenceReplay(q, sc, ControlLaw::Classical, DepthSource::Constant), std::invalid_argument)
      << "chi* needs desired.depths";
  q.frameStamp[0] = 0.5; // exposed after the last period: pending at the end, never delivered
  q.frameArrival[0] = 0.5;
  q.desiredDepths = headerOf(sc, 0).desiredDepths;
  SequenceReplay late(q, sc);
  EXPECT_EQ(late.run().framesPending, 1u);
  EXPECT_EQ(late.log().status, "braking") << "never measured";
}

TEST(CaseSimulation, RefusesARecorderMadeForAnotherRun)
{
  Scenario sc;
  Sequence h = headerOf(sc, 0);
  h.dt = 2e-3;
  EXPECT_THROW(CaseSimulation(sc, Case::Active, nullptr, nullptr,
                              std::make_shared<SequenceRecorder>(freshFolder("test_replay", "dt").string(), h)),
               std::invalid_argument);
  EXPECT_THROW(CaseSimulation(sc, Case::Active, nullptr, nullptr,
                              std::make_shared<SequenceRecorder>(freshFolder("test_replay", "images").string(),
                                                                 headerOf(sc, 0),
                                                                 SequenceRecorder::Frames::Images)),
               std::invalid_argument)
      << "a geometric sensor has no images";
  auto used = std::make_shared<SequenceRecorder>(freshFolder("test_replay", "used").string(), headerOf(sc, 0));
  used->period(0, 1e-3, vpColVector(6, 0.0));
  EXPECT_THROW(CaseSimulation(sc, Case::Active, nullptr, nullptr, used), std::invalid_argument);
}
