#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include <visp3/core/vpMeterPixelConversion.h>

#include <visp_active/Scenario.h>
#include <visp_active/TagDetector.h>
#include <visp_active/TagScene.h>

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
} // namespace

TEST(TagDetector, CornersCarryNoOffsetFromTheProjectedGroundTruth)
{
  const CameraSettings camera;
  TagScene scene(kTexture, 0.10, camera);
  TagDetector detector(camera.parameters());
  const vpMatrix P = scene.tagCorners();
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  unsigned int n = 0;
  vpImage<unsigned char> I;
  for (const auto &cMo : scenarioPoses(60)) {
    scene.render(cMo, I);
    vpColVector s;
    std::vector<vpImagePoint> corners;
    ASSERT_TRUE(detector.detect(I, s, corners)) << "tag not found at pose\n" << cMo;
    for (unsigned int k = 0; k < 4; ++k) {
      double c[3];
      for (unsigned int r = 0; r < 3; ++r)
        c[r] = cMo[r][0] * P[k][0] + cMo[r][1] * P[k][1] + cMo[r][3];
      double u, v;
      vpMeterPixelConversion::convertPoint(camera.parameters(), c[0] / c[2], c[1] / c[2], u, v);
      const double du = corners[k].get_u() - u, dv = corners[k].get_v() - v;
      ASSERT_LT(std::hypot(du, dv), 2.0) << "corner " << k << " matched to the wrong point";
      sum[0] += du;
      sum[1] += dv;
      sq[0] += du * du;
      sq[1] += dv * dv;
      ++n;
    }
  }
  // The accuracy targets: |mean| < 0.1 px (no systematic offset) and RMS <= 0.2 px per axis.
  for (unsigned int a = 0; a < 2; ++a) {
    EXPECT_LT(std::abs(sum[a] / n), 0.1) << (a ? "v" : "u") << " mean offset";
    EXPECT_LE(std::sqrt(sq[a] / n), 0.2) << (a ? "v" : "u") << " RMS";
  }
  RecordProperty("mean_u", std::to_string(sum[0] / n));
  RecordProperty("mean_v", std::to_string(sum[1] / n));
  RecordProperty("rms_u", std::to_string(std::sqrt(sq[0] / n)));
  RecordProperty("rms_v", std::to_string(std::sqrt(sq[1] / n)));
  std::cout << "corner error over " << n / 4 << " poses: mean (" << sum[0] / n << ", " << sum[1] / n << ") px, RMS ("
            << std::sqrt(sq[0] / n) << ", " << std::sqrt(sq[1] / n) << ") px\n";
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

TEST(TagDetector, FeaturesAreTheNormalizedCorners)
{
  const CameraSettings camera;
  TagScene scene(kTexture, 0.10, camera);
  TagDetector detector(camera.parameters());
  vpImage<unsigned char> I;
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

TEST(TagDetector, NoTagNoDetection)
{
  const CameraSettings camera;
  TagScene scene(kTexture, 0.10, camera);
  TagDetector detector(camera.parameters());
  vpImage<unsigned char> I;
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
