#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <iostream>
#include <random>
#include <utility>

#include <visp3/core/vpMeterPixelConversion.h>

#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/vision/ImageSensor.h>
#include <visp_active/simulation/Scenario.h>
#include <visp_active/vision/TagDetector.h>
#include <visp_active/vision/TagScene.h>

using namespace visp_active;

namespace
{
const std::string kTexture = std::string(VISP_ACTIVE_DATA_DIR) + "/tag36h11_0.png";

/*! Poses spanning the scenario: offsets up to 5 cm, depth 0.5-0.8 m, tilt up to 20 deg, roll up to 45 deg. */
std::vector<vpHomogeneousMatrix> scenarioPoses(unsigned int count)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<vpHomogeneousMatrix> poses;
  for (unsigned int k = 0; k < count; ++k)
    poses.push_back(Scenario::poseFromDegrees(0.05 * u(rng), 0.05 * u(rng), 0.65 + 0.15 * u(rng), 20 * u(rng),
                                              20 * u(rng), 45 * u(rng)));
  return poses;
}

/*! Corner errors against the projected ground truth over poses, per axis. */
struct CornerErrors {
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  unsigned int n = 0;
  double mean(unsigned int a) const { return sum[a] / n; }
  double rms(unsigned int a) const { return std::sqrt(sq[a] / n); }
};

/*! The black square's projected corners at cMo (pixels, scenario order). */
std::vector<vpImagePoint> projectedCorners(const TagScene &scene, const vpHomogeneousMatrix &cMo)
{
  const vpMatrix P = scene.tagCorners();
  std::vector<vpImagePoint> corners(4);
  for (unsigned int k = 0; k < 4; ++k) {
    double c[3];
    for (unsigned int r = 0; r < 3; ++r)
      c[r] = cMo[r][0] * P[k][0] + cMo[r][1] * P[k][1] + cMo[r][3];
    vpMeterPixelConversion::convertPoint(scene.camera().parameters(), c[0] / c[2], c[1] / c[2], corners[k]);
  }
  return corners;
}

/*! The window ImageSensor would search for a perfect prediction, and its decimation. */
vpRect windowAround(const std::vector<vpImagePoint> &corners, double &decimation)
{
  double left = 1e9, right = -1e9, top = 1e9, bottom = -1e9, shortest = 1e9;
  for (unsigned int k = 0; k < 4; ++k) {
    left = std::min(left, corners[k].get_u());
    right = std::max(right, corners[k].get_u());
    top = std::min(top, corners[k].get_v());
    bottom = std::max(bottom, corners[k].get_v());
    shortest = std::min(shortest, vpImagePoint::distance(corners[k], corners[(k + 1) % 4]));
  }
  const double margin = ImageSensor::kWindowMargin * std::max(right - left, bottom - top);
  decimation = TagDetector::decimationFor(shortest / TagScene::kTagCells);
  return vpRect(vpImagePoint(top - margin, left - margin), vpImagePoint(bottom + margin, right + margin));
}

void expectAccurate(const CornerErrors &e, const std::string &path)
{
  // The accuracy targets: |mean| < 0.1 px (no systematic offset) and RMS <= 0.2 px per axis.
  for (unsigned int a = 0; a < 2; ++a) {
    EXPECT_LT(std::abs(e.mean(a)), 0.1) << path << ": " << (a ? "v" : "u") << " mean offset";
    EXPECT_LE(e.rms(a), 0.2) << path << ": " << (a ? "v" : "u") << " RMS";
  }
  std::cout << path << ": corner error over " << e.n / 4 << " poses: mean (" << e.mean(0) << ", " << e.mean(1)
            << ") px, RMS (" << e.rms(0) << ", " << e.rms(1) << ") px\n";
}
} // namespace

/*! The default camera (640x480), the tag's texture at 0.10 m, ViSP's detector, an image to render into. */
class RenderedTag : public ::testing::Test
{
protected:
  const CameraSettings camera;
  TagScene scene{kTexture, 0.10, camera};
  TagDetector detector{camera.parameters()};
  vpImage<unsigned char> I;
};

TEST_F(RenderedTag, CornersCarryNoOffsetFromTheProjectedGroundTruth)
{
  CornerErrors full, window;
  for (const auto &cMo : scenarioPoses(60)) {
    scene.render(cMo, I);
    const std::vector<vpImagePoint> truth = projectedCorners(scene, cMo);
    double decimation;
    const vpRect around = windowAround(truth, decimation);
    for (CornerErrors *e : {&full, &window}) {
      vpColVector s;
      std::vector<vpImagePoint> corners;
      const bool found =
          e == &full ? detector.detect(I, s, corners) : detector.detect(I, around, decimation, s, corners);
      ASSERT_TRUE(found) << (e == &full ? "full image" : "window") << ": tag not found at pose\n" << cMo;
      for (unsigned int k = 0; k < 4; ++k) {
        const double du = corners[k].get_u() - truth[k].get_u(), dv = corners[k].get_v() - truth[k].get_v();
        ASSERT_LT(std::hypot(du, dv), 2.0) << "corner " << k << " matched to the wrong point";
        e->sum[0] += du;
        e->sum[1] += dv;
        e->sq[0] += du * du;
        e->sq[1] += dv * dv;
        ++e->n;
      }
    }
  }
  expectAccurate(full, "full image, decimation 1");
  expectAccurate(window, "window, decimationFor()");
  RecordProperty("rms_u", std::to_string(full.rms(0)));
  RecordProperty("rms_v", std::to_string(full.rms(1)));
  RecordProperty("window_rms_u", std::to_string(window.rms(0)));
  RecordProperty("window_rms_v", std::to_string(window.rms(1)));
}

TEST_F(RenderedTag, DecimationForKeepsTheCornersAtEveryDistance)
{
  // From 0.3 m (cells of 33 px: decimation 4) to 4 m (2.5 px: 1). At full resolution the worst
  // corner over such poses is 0.7 px off; coarser decimations miss tags and place corners pixels
  // off (measured: decimation 3 at 4-px cells missed 7 tags of 20 and put a corner 5.6 px off).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double z : {0.3, 0.5, 0.8, 1.2, 1.6, 2.0, 2.5, 3.0, 4.0})
    for (unsigned int k = 0; k < 8; ++k) {
      const vpHomogeneousMatrix cMo =
          Scenario::poseFromDegrees(0.02 * z * u(rng), 0.02 * z * u(rng), z, 30 * u(rng), 30 * u(rng), 180 * u(rng));
      scene.render(cMo, I);
      const std::vector<vpImagePoint> truth = projectedCorners(scene, cMo);
      double decimation;
      const vpRect around = windowAround(truth, decimation);
      vpColVector s;
      std::vector<vpImagePoint> corners;
      ASSERT_TRUE(detector.detect(I, around, decimation, s, corners)) << "z = " << z << ", decimation " << decimation;
      for (unsigned int c = 0; c < 4; ++c)
        EXPECT_LT(vpImagePoint::distance(corners[c], truth[c]), 1.0) << "z = " << z << ", decimation " << decimation;
    }
  EXPECT_EQ(TagDetector::decimationFor(33.3), TagDetector::kMaxDecimation);
  EXPECT_EQ(TagDetector::decimationFor(2.5), 1.0);
}

TEST_F(RenderedTag, WindowSearchFindsOnlyWhatIsInside)
{
  const Scenario sc;
  scene.render(sc.cMo, I);
  const std::vector<vpImagePoint> truth = projectedCorners(scene, sc.cMo);
  double decimation;
  const vpRect around = windowAround(truth, decimation);
  vpColVector s;
  std::vector<vpImagePoint> corners;
  ASSERT_TRUE(detector.detect(I, around, decimation, s, corners));
  for (unsigned int c = 0; c < 4; ++c)
    EXPECT_LT(vpImagePoint::distance(corners[c], truth[c]), 1.0) << "corners given in the whole image's pixels";
  const vpRect half(around.getLeft(), around.getTop(), around.getWidth() / 2, around.getHeight());
  EXPECT_FALSE(detector.detect(I, half, decimation, s, corners)) << "half the tag";
  EXPECT_FALSE(detector.detect(I, vpRect(-100, -100, 50, 50), 1, s, corners)) << "outside the image";
  EXPECT_FALSE(detector.detect(I, vpRect(around.getLeft(), around.getTop(), 3, 3), 1, s, corners)) << "3x3 pixels";
  EXPECT_THROW(detector.detect(I, around, 0.5, s, corners), std::invalid_argument);
}

TEST(TagDetector, ImagesTooSmallForTheDetectorGiveNoDetection)
{
  // These sizes crashed inside the AprilTag library (SIGFPE at 0x0, SIGSEGV at 1x1, 2x2, 0x10; reads
  // out of bounds, seen by valgrind, below 4 decimated pixels a side); each case runs the library.
  const CameraSettings camera;
  vpColVector s;
  std::vector<vpImagePoint> corners;
  for (double decimation : {1.0, 1.5, 2.0, 3.0}) {
    DetectorSettings settings;
    settings.decimation = decimation;
    TagDetector detector(camera.parameters(), settings);
    const unsigned int smallest = TagDetector::minImageSide(decimation);
    for (const auto &[h, w] : {std::make_pair(0u, 0u), std::make_pair(1u, 1u), std::make_pair(2u, 2u),
                               std::make_pair(0u, 10u), std::make_pair(10u, 0u), std::make_pair(3u, 16u),
                               std::make_pair(16u, smallest - 1), std::make_pair(smallest, smallest)}) {
      vpImage<unsigned char> I(h, w, 0);
      for (unsigned int i = 0; i < I.getSize(); ++i)
        I.bitmap[i] = static_cast<unsigned char>(97 * i); // some texture, so that the library looks for quads
      EXPECT_FALSE(detector.detect(I, s, corners)) << h << "x" << w << ", decimation " << decimation;
    }
  }
  EXPECT_EQ(TagDetector::minImageSide(1), 4u);
  EXPECT_EQ(TagDetector::minImageSide(1.5), 8u);
}

TEST(TagDetector, ImagesTooLargeForTheDetectorAreRefused)
{
  // apriltag_quad_thresh asserts a side under 32768, aborting the process
  TagDetector detector(CameraSettings().parameters());
  vpColVector s;
  std::vector<vpImagePoint> corners;
  EXPECT_FALSE(detector.detect(vpImage<unsigned char>(16, TagDetector::kMaxImageSide, 128), s, corners));
  EXPECT_THROW(detector.detect(vpImage<unsigned char>(16, TagDetector::kMaxImageSide + 1, 128), s, corners),
               std::invalid_argument);
  EXPECT_THROW(detector.detect(vpImage<unsigned char>(TagDetector::kMaxImageSide + 1, 16, 128), s, corners),
               std::invalid_argument);
}

TEST_F(RenderedTag, FeaturesAreTheNormalizedCorners)
{
  const Scenario sc;
  scene.render(sc.cdMo, I);
  vpColVector s, sTrue, chi;
  std::vector<vpImagePoint> corners;
  ASSERT_TRUE(detector.detect(I, s, corners));
  sc.project(sc.cdMo, sTrue, chi);
  for (unsigned int i = 0; i < 8; ++i)
    // At this fronto-parallel pose the tag's edges fall exactly on pixel centres (u = 240, 400), half
    // grey, the one configuration where the detector's threshold decides a whole pixel of edge: within
    // 1 px here (0.21 px measured); the pose sweep above shows no bias in general.
    EXPECT_NEAR(s[i], sTrue[i], 1.0 / 800) << i;
}

TEST_F(RenderedTag, NoTagNoDetection)
{
  scene.render(Scenario::poseFromDegrees(0.5, 0, 0.5, 0, 0, 0), I); // tag far outside the view
  vpColVector s;
  std::vector<vpImagePoint> corners;
  EXPECT_FALSE(detector.detect(I, s, corners));
  EXPECT_THROW(TagScene("/nonexistent/tag.png", 0.1, camera), std::runtime_error);
  DetectorSettings bad;
  bad.decimation = 0.5;
  EXPECT_THROW(TagDetector(camera.parameters(), bad), std::invalid_argument);
  bad.decimation = std::numeric_limits<double>::infinity();
  EXPECT_THROW(TagDetector(camera.parameters(), bad), std::invalid_argument);
}
