#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/vision/ImageSensor.h>
#include <visp_active/core/SfmModel.h>

using namespace visp_active;

namespace
{
/*! Exact projection at a camera rate, blind during [blindFrom, blindUntil). */
class BlindingSensor : public GeometricSensor
{
public:
  BlindingSensor(const Scenario &sc, double rate, double blindFrom, double blindUntil)
    : GeometricSensor(sc, rate), m_from(blindFrom), m_until(blindUntil), m_dt(sc.dt)
  {
  }
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override
  {
    const double t = m_calls++ * period();
    return !(t >= m_from && t < m_until) && GeometricSensor::measure(cMo, s);
  }

private:
  double m_from, m_until, m_dt;
  unsigned int m_calls = 0;
};
} // namespace

TEST(FeatureSensor, SixtyHertzOnAOneMillisecondLoop)
{
  const GeometricSensor sensor(Scenario(), 60);
  std::vector<unsigned int> frames;
  for (unsigned int k = 0; k < 1000; ++k)
    if (sensor.frameDue(k, 1e-3))
      frames.push_back(k);
  EXPECT_EQ(frames.size(), 60u);
  for (size_t i = 1; i < frames.size(); ++i) {
    const unsigned int gap = frames[i] - frames[i - 1];
    EXPECT_TRUE(gap == 16 || gap == 17) << gap;
  }
  EXPECT_TRUE(GeometricSensor(Scenario()).frameDue(123, 1e-3)) << "rate 0: every step";
  EXPECT_THROW(GeometricSensor(Scenario(), -1), std::invalid_argument);
}

TEST(FeatureSensor, LostTargetEndsAtRestAfterTheTimeout)
{
  Scenario sc;
  auto sensor = std::make_shared<BlindingSensor>(sc, 60, 1.0, 1e9);
  CaseSimulation sim(sc, Case::Active, sensor);
  const CaseLog &log = sim.run();
  EXPECT_EQ(log.status, "target_lost") << log.message;
  // the last frame seen is the last one before 1.0 s; lost lost_timeout later, to within a step
  EXPECT_NEAR(log.tLost, 1.0 - sensor->period() + sc.lostTimeout, sensor->period() + sc.dt);
  const size_t last = log.size() - 1;
  double speed = 0;
  for (unsigned int j = 0; j < 6; ++j)
    speed += log.u[6 * last + j] * log.u[6 * last + j];
  EXPECT_LT(std::sqrt(speed), 1e-4) << "brought to rest";
  EXPECT_GT(log.t.back(), log.tLost) << "everything up to the stop is logged";
}

TEST(FeatureSensor, ShortGapIsBridgedByPrediction)
{
  Scenario sc;
  for (Case c : {Case::Active, Case::Observer, Case::Constant, Case::Truth}) {
    CaseSimulation sim(sc, c, std::make_shared<BlindingSensor>(sc, 30, 1.0, 1.15)); // shorter than lost_timeout
    const CaseLog &log = sim.run();
    EXPECT_EQ(log.status, "completed") << caseName(c) << ": " << log.message;
    EXPECT_LT(log.nuTrue.back(), 1e-4 * log.nuTrue.front()) << caseName(c);
  }
}

TEST(FeatureSensor, ObserverInTheLoopWeighsEachMeasurementByItsInterval)
{
  // Case 2 with exact measurements at 60 Hz against every step: the sampled observer's deviation is
  // first order in w T, w = sqrt(alpha) sigma_max the fastest error rate of the run; allow 3 w T.
  // Were each measurement's innovation applied for one step only, the observer would be 16 times slower.
  Scenario sc;
  sc.duration = 1.0;
  CaseSimulation every(sc, Case::Observer);
  CaseSimulation sampled(sc, Case::Observer, std::make_shared<GeometricSensor>(sc, 60.0));
  const CaseLog &a = every.run(), &b = sampled.run();
  double sigmaMax = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const vpColVector s(std::vector<double>(a.s.begin() + 8 * k, a.s.begin() + 8 * k + 8));
    const vpColVector u(std::vector<double>(a.u.begin() + 6 * k, a.u.begin() + 6 * k + 6));
    const vpColVector sigma2 = SfmModel::sigmaSquared(s, u);
    for (unsigned int i = 0; i < sigma2.size(); ++i)
      sigmaMax = std::max(sigmaMax, std::sqrt(sigma2[i]));
  }
  const double wT = std::sqrt(sc.alpha) * sigmaMax / 60.0;
  for (size_t k : {size_t(500), size_t(1000)})
    EXPECT_NEAR(b.zNorm[k] / a.zNorm[k], 1.0, 3 * wT) << "t = " << a.t[k] << " s, w T = " << wT;
}

namespace
{
ImageSettings imageSettings()
{
  ImageSettings settings;
  settings.texture = std::string(VISP_ACTIVE_DATA_DIR) + "/tag36h11_0.png";
  return settings;
}
} // namespace

TEST(ImageSensor, SearchesThePredictedWindowFirst)
{
  Scenario sc;
  sc.duration = 0.5;
  auto windowed = std::make_shared<ImageSensor>(imageSettings(), sc.camera, sc.points);
  CaseSimulation(sc, Case::Active, windowed).run();
  // every frame but the first, which has no prediction, is found in its window
  EXPECT_EQ(windowed->detections(), windowed->frames());
  EXPECT_EQ(windowed->windowDetections(), windowed->frames() - 1);

  ImageSettings settings = imageSettings();
  settings.searchWindow = false;
  auto whole = std::make_shared<ImageSensor>(settings, sc.camera, sc.points);
  CaseSimulation(sc, Case::Active, whole).run();
  EXPECT_EQ(whole->detections(), whole->frames());
  EXPECT_EQ(whole->windowDetections(), 0u);
}

TEST(ImageSensor, WrongPredictionFallsBackToTheWholeImage)
{
  const Scenario sc;
  ImageSensor sensor(imageSettings(), sc.camera, sc.points);
  vpColVector s, chi;
  sc.project(sc.cMo, s, chi);
  vpColVector elsewhere = s;
  for (unsigned int i = 0; i < 8; i += 2)
    elsewhere[i] += 0.25; // 200 px to the right
  sensor.predict(elsewhere);
  EXPECT_GT(sensor.window().getArea(), 0);
  vpColVector measured;
  ASSERT_TRUE(sensor.measure(sc.cMo, measured));
  EXPECT_EQ(sensor.windowDetections(), 0u);
  EXPECT_LT((measured - s).frobeniusNorm(), 4.0 / 800) << "found in the whole image";
  EXPECT_EQ(sensor.window().getArea(), 0) << "a prediction serves one frame";

  sensor.predict(s);
  ASSERT_TRUE(sensor.measure(sc.cMo, measured));
  EXPECT_EQ(sensor.windowDetections(), 1u);
  EXPECT_THROW(sensor.predict(vpColVector(6, 0.0)), std::invalid_argument);
}

TEST(ImageSensor, WindowDecimationFollowsThePredictedCells)
{
  const Scenario sc;
  ImageSettings settings = imageSettings();
  ImageSensor sensor(settings, sc.camera, sc.points);
  vpColVector s, chi;
  sc.project(Scenario::poseFromDegrees(0, 0, 0.3, 0, 0, 0), s, chi); // 267-px square, 33-px cells
  sensor.predict(s);
  EXPECT_EQ(sensor.windowDecimation(), TagDetector::kMaxDecimation);
  const double side = 0.1 * 800 / 0.3, margin = ImageSensor::kWindowMargin * side;
  EXPECT_NEAR(sensor.window().getWidth(), side + 2 * margin + 1, 1e-6) << "vpRect counts both ends";
  sc.project(Scenario::poseFromDegrees(0, 0, 3.0, 0, 0, 0), s, chi); // 3.3-px cells
  sensor.predict(s);
  EXPECT_EQ(sensor.windowDecimation(), 1.0);
  settings.detector.decimation = 2;
  ImageSensor coarse(settings, sc.camera, sc.points);
  coarse.predict(s);
  EXPECT_EQ(coarse.windowDecimation(), 2.0) << "never finer than detector.decimation";
}

TEST(ImageSensor, BlurWiderThanTheImageIsRefused)
{
  ImageSettings settings = imageSettings();
  settings.faults.blurSigma = 85;
  try {
    settings.validate(CameraSettings());
    FAIL() << "blur_sigma 85 accepted at 640x480";
  } catch (const std::invalid_argument &err) {
    EXPECT_NE(std::string(err.what()).find("faults.blur_sigma"), std::string::npos) << err.what();
  }
}

namespace
{
/*! A sensor that says nothing of its error (FeatureSensor's default errorFloor). */
class SilentSensor : public FeatureSensor
{
public:
  bool measure(const vpHomogeneousMatrix &, vpColVector &) override { return false; }
  std::string mode() const override { return "silent"; }
};

/*! The RMS norm of the detected corners' error over \p views views within a pixel of \p cdMo,
    drawn from \p seed, each detected in the whole image: errorFloor's quantity, computed apart. */
double detectedErrorRms(const ImageSettings &settings, const Scenario &sc, unsigned int views, unsigned int seed)
{
  ImageSettings whole = settings;
  whole.searchWindow = false;
  ImageSensor sensor(whole, sc.camera, sc.points);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> within(-1, 1);
  const double pixel = 1 / sc.camera.parameters().get_px();
  double squares = 0;
  for (unsigned int k = 0; k < views; ++k) {
    const vpTranslationVector t(within(rng) * 0.5 * pixel, within(rng) * 0.5 * pixel, within(rng) * 0.5 * pixel);
    const vpThetaUVector r(within(rng) * pixel, within(rng) * pixel, within(rng) * pixel);
    const vpHomogeneousMatrix cMo = vpHomogeneousMatrix(t, r) * sc.cdMo; // the tag 0.5 m away at cdMo
    vpColVector s, sTrue, chi;
    sc.project(cMo, sTrue, chi);
    EXPECT_TRUE(sensor.measure(cMo, s));
    squares += (s - sTrue).sumSquare();
  }
  return std::sqrt(squares / views);
}
} // namespace

TEST(FeatureSensor, ErrorFloorIsZeroForExactFeaturesAndUnknownByDefault)
{
  const Scenario sc;
  EXPECT_EQ(GeometricSensor(sc).errorFloor(sc.cdMo), 0.0);
  EXPECT_TRUE(std::isnan(SilentSensor().errorFloor(sc.cdMo)));
}

TEST(ImageSensor, ErrorFloorIsTheDetectorsRmsErrorNearTheGoal)
{
  const Scenario sc;
  ImageSensor sensor(imageSettings(), sc.camera, sc.points);
  const double floor = sensor.errorFloor(sc.cdMo);
  EXPECT_EQ(sensor.frames(), 0u) << "measured by a sensor of its own";
  EXPECT_EQ(sensor.errorFloor(sc.cdMo), floor) << "seeded: the same floor";
  // The same quantity from other views: if the 8 coordinates' errors were Gaussian, each RMS over
  // 32 views would be off by 4.4 % (sqrt(2 / 256) / 2), their ratio by 6 %: 4 of those, 25 %.
  const double apart = detectedErrorRms(imageSettings(), sc, ImageSensor::kFloorViews, 77);
  EXPECT_GT(floor, 0.0);
  EXPECT_NEAR(floor / apart, 1.0, 0.25) << "floor " << floor << ", apart " << apart;
  std::cout << "errorFloor " << floor << ", from 32 other views searched in the whole image " << apart << std::endl;
  ImageSettings noisy = imageSettings();
  noisy.faults.noiseSigma = 20; // grey levels of pixel noise move the corners further
  EXPECT_GT(ImageSensor(noisy, sc.camera, sc.points).errorFloor(sc.cdMo), floor);
  vpHomogeneousMatrix behind = sc.cdMo;
  behind[2][3] = -0.5;
  EXPECT_TRUE(std::isnan(sensor.errorFloor(behind))) << "no view of the tag";
}

TEST(ImageSensor, EarlyStopAtTheFloorKeepsTheFullRunsMetrics)
{
  // A 30 Hz camera's features carry the detector's error: nu and the twist never reach the
  // geometric stop's tolerances, the floor rule stops each case once nu and the estimate are
  // stationary at it. The runs are the same up to the stop: what the rest of the full run changes
  // is what the early one misses.
  ImageSettings settings = imageSettings();
  settings.rate = 30;
  for (Case c : {Case::Active, Case::Observer, Case::Constant, Case::Truth}) {
    Scenario sc;
    CaseSimulation full(sc, c, std::make_shared<ImageSensor>(settings, sc.camera, sc.points));
    sc.earlyStop = true;
    CaseSimulation early(sc, c, std::make_shared<ImageSensor>(settings, sc.camera, sc.points));
    const CaseLog &all = full.run(), &cut = early.run();
    const CaseMetrics &a = all.metrics, &b = cut.metrics;
    const double band = CaseMetrics::kFloorBand * a.nuFloor;
    ASSERT_TRUE(b.earlyStop) << caseName(c) << ": " << cut.message;
    EXPECT_LT(b.tEnd, sc.duration - 1) << caseName(c);
    EXPECT_EQ(b.tNu1pct, a.tNu1pct) << caseName(c);
    EXPECT_TRUE(b.tZ10pct == a.tZ10pct || (std::isnan(a.tZ10pct) && std::isnan(b.tZ10pct))) << caseName(c);
    // both at the floor: nu, measured or true, within the band of it
    EXPECT_LE(b.nuFinal, band) << caseName(c);
    EXPECT_LE(a.nuFinal, band) << caseName(c);
    EXPECT_LE(std::abs(b.nuTrueFinal - a.nuTrueFinal), band) << caseName(c);
    // the estimate drifts by at most stop_tolerance of itself after the stop; z also moves with
    // the true inverse depths, which the camera's motion at its floor changes
    const size_t k = static_cast<size_t>(std::lround(b.tEnd / sc.dt)), n = sc.pointCount(), last = all.size() - 1;
    vpColVector chiHatStop(n), chiStop(n), chiEnd(n);
    for (size_t i = 0; i < n; ++i) {
      chiHatStop[i] = all.chiHat[k * n + i];
      chiStop[i] = all.chi[k * n + i];
      chiEnd[i] = all.chi[last * n + i];
    }
    EXPECT_LE(std::abs(b.zFinal - a.zFinal),
              sc.stopTolerance * chiHatStop.frobeniusNorm() + (chiEnd - chiStop).frobeniusNorm() + 1e-15)
        << caseName(c); // 1e-15: case 4's z is 0 (its estimate is the truth)
  }
}
