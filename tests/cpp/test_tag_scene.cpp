#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <random>

#include <visp3/io/vpImageIo.h>
#include <visp3/robot/vpImageSimulator.h>

#include <visp_active/simulation/Scenario.h>
#include <visp_active/vision/TagDetector.h>
#include <visp_active/vision/TagScene.h>

using namespace visp_active;

namespace
{
const std::string kTexture = std::string(VISP_ACTIVE_DATA_DIR) + "/tag36h11_0.png";
constexpr double kTagSize = 0.10;

/*! vpImageSimulator showing the scene's texture. vpImageSimulator maps the centres of texels 0 and
    W - 1 onto the corners it is given; given the centres of the corner texels, its image is
    TagScene's up to interpolation. */
vpImageSimulator referenceSimulator()
{
  vpImage<unsigned char> texture;
  vpImageIo::read(texture, kTexture);
  const double side = kTagSize * TagScene::kTextureCells / TagScene::kTagCells;
  const double hx = 0.5 * side * (1 - 1.0 / texture.getWidth()), hy = 0.5 * side * (1 - 1.0 / texture.getHeight());
  const double corners[4][2] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}; // image TL, TR, BR, BL
  vpColVector X[4];
  for (unsigned int k = 0; k < 4; ++k)
    X[k] = vpColVector({corners[k][0], corners[k][1], 0});
  vpImageSimulator simulator(vpImageSimulator::GRAY_SCALED);
  simulator.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  simulator.init(texture, X);
  return simulator;
}

/*! How TagScene's image I differs from vpImageSimulator's. */
struct Difference {
  double meanAbs = 0;           //!< mean |I - J| over the pixels vpImageSimulator draws
  unsigned int extra = 0;       //!< pixels drawn in I only (I not background there)
  unsigned int rows = 0, cols = 0; //!< image rows and columns where vpImageSimulator draws
};

/*! I against J, the reference's image from pose cMo; the reference is rendered over a second
    background too, so that the pixels it draws are known exactly (one may have the background's grey). */
Difference compare(const vpImage<unsigned char> &I, vpImageSimulator &reference, const vpHomogeneousMatrix &cMo,
                   const vpCameraParameters &camera, vpImage<unsigned char> &J)
{
  J.resize(I.getHeight(), I.getWidth());
  vpImage<unsigned char> J0(I.getHeight(), I.getWidth());
  reference.setCameraPosition(cMo);
  reference.setCleanPreviousImage(true, vpColor(TagScene::kBackground, TagScene::kBackground, TagScene::kBackground));
  reference.getImage(J, camera);
  reference.setCleanPreviousImage(true, vpColor::black);
  reference.getImage(J0, camera);
  Difference d;
  std::vector<bool> rows(I.getHeight()), cols(I.getWidth());
  unsigned int drawn = 0;
  for (unsigned int i = 0; i < I.getHeight(); ++i)
    for (unsigned int j = 0; j < I.getWidth(); ++j)
      if (J[i][j] == J0[i][j]) {
        d.meanAbs += std::abs(I[i][j] - J[i][j]);
        ++drawn;
        rows[i] = cols[j] = true;
      } else {
        d.extra += I[i][j] != TagScene::kBackground;
      }
  d.meanAbs /= std::max(drawn, 1u);
  d.rows = static_cast<unsigned int>(std::count(rows.begin(), rows.end(), true));
  d.cols = static_cast<unsigned int>(std::count(cols.begin(), cols.end(), true));
  return d;
}
} // namespace

TEST(TagScene, IsVpImageSimulatorsImageUpToInterpolation)
{
  const CameraSettings camera;
  TagScene scene(kTexture, kTagSize, camera);
  vpImageSimulator reference = referenceSimulator();
  TagDetector detector(camera.parameters());
  std::vector<vpHomogeneousMatrix> poses = {
      Scenario().cMo, Scenario().cdMo,
      Scenario::poseFromDegrees(0, 0, 0.3, 0, 0, 0),     // texture beyond the image
      Scenario::poseFromDegrees(0.2, 0.1, 0.6, 0, 0, 0), // partly outside
      Scenario::poseFromDegrees(0, 0, 0.6, 50, 0, 10),   // steep tilt
      Scenario::poseFromDegrees(0, 0, 1.5, -20, 30, 170),
      // the plane through the camera's centre: part of the texture behind the camera
      Scenario::poseFromDegrees(0, 0, 0.02, 80, 0, 0), Scenario::poseFromDegrees(0.01, 0, 0.03, -70, 10, 20)};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (unsigned int k = 0; k < 6; ++k)
    poses.push_back(Scenario::poseFromDegrees(0.05 * u(rng), 0.05 * u(rng), 0.65 + 0.15 * u(rng), 25 * u(rng),
                                              25 * u(rng), 180 * u(rng)));
  vpImage<unsigned char> I, J;
  for (const auto &cMo : poses) {
    scene.render(cMo, I);
    const Difference d = compare(I, reference, cMo, camera.parameters(), J);
    // vpImage::getValue truncates the interpolated grey level where TagScene rounds it: at most 0.05
    // levels on average over these poses. The conventions this guards against differ by far more: a
    // half-pixel shift gives 1.3 levels or more where the tag is in view, vpImageSimulator's own
    // W / (W - 1) stretch 0.6 or more.
    EXPECT_LT(d.meanAbs, 0.1) << cMo;
    // vpImageSimulator skips the last row and column of the box it renders; a few more pixels on the
    // texture's boundary are decided by rounding
    EXPECT_LE(d.extra, d.rows + d.cols + 10) << cMo;
    vpColVector s, sRef;
    std::vector<vpImagePoint> corners, cornersRef;
    const bool found = detector.detect(I, s, corners);
    ASSERT_EQ(found, detector.detect(J, sRef, cornersRef)) << cMo;
    for (unsigned int c = 0; found && c < 4; ++c)
      // The detector is not continuous in the image: at cdMo the tag's edges fall on pixel centres,
      // grey 127.5, which vpImageSimulator truncates to black for the detector's threshold and
      // TagScene rounds to white, moving the fitted corners by 0.23 px; elsewhere by under 0.03 px.
      EXPECT_LT(vpImagePoint::distance(corners[c], cornersRef[c]), 0.3) << "corner " << c << " at\n" << cMo;
  }
}

TEST(TagScene, ShowsOnlyTheBackgroundWhenTheTextureIsNotInView)
{
  const CameraSettings camera;
  TagScene scene(kTexture, kTagSize, camera);
  const auto onlyBackground = [&](const vpHomogeneousMatrix &cMo) {
    vpImage<unsigned char> I;
    scene.render(cMo, I);
    EXPECT_EQ(I.getHeight(), camera.height);
    EXPECT_EQ(I.getWidth(), camera.width);
    return std::all_of(I.bitmap, I.bitmap + I.getSize(), [](unsigned char g) { return g == TagScene::kBackground; });
  };
  EXPECT_TRUE(onlyBackground(Scenario::poseFromDegrees(0, 0, 0.6, 180, 0, 0))) << "back side";
  EXPECT_TRUE(onlyBackground(Scenario::poseFromDegrees(0, 0, -0.6, 0, 0, 0))) << "behind the camera";
  EXPECT_TRUE(onlyBackground(Scenario::poseFromDegrees(0, 0, 0.6, 90, 0, 0))) << "edge-on";
  EXPECT_TRUE(onlyBackground(Scenario::poseFromDegrees(0.5, 0, 0.5, 0, 0, 0))) << "beside the view";
  EXPECT_FALSE(onlyBackground(Scenario().cMo));
}

TEST(TagScene, TextureTooSmallToInterpolateIsRefused)
{
  const std::string path = testing::TempDir() + "texture_1x2.png";
  vpImageIo::write(vpImage<unsigned char>(1, 2, 255), path);
  try {
    TagScene(path, kTagSize, CameraSettings());
    FAIL() << "a 1-row texture accepted";
  } catch (const std::runtime_error &err) {
    EXPECT_NE(std::string(err.what()).find("texture_1x2.png"), std::string::npos) << err.what();
  }
}

TEST(TagScene, BlurWiderThanTheImageIsRefused)
{
  // vpImageFilter mirrors the image at its borders: a kernel of 2 ceil(3 sigma) + 1 pixels needs a
  // side of 2 ceil(3 sigma); beyond, it reads outside the image (blur_sigma = 85 at 640x480 crashed).
  CameraSettings camera;
  camera.width = 64;
  camera.height = 48;
  ImageFaults faults;
  faults.blurSigma = 8.0; // kernel 49: the largest that fits 48 rows
  vpImage<unsigned char> I;
  TagScene(kTexture, kTagSize, camera, faults).render(Scenario().cMo, I);
  EXPECT_EQ(I.getHeight(), 48u);
  faults.blurSigma = 8.01;
  try {
    TagScene(kTexture, kTagSize, camera, faults);
    FAIL() << "blur_sigma 8.01 accepted at 64x48";
  } catch (const std::invalid_argument &err) {
    EXPECT_NE(std::string(err.what()).find("faults.blur_sigma"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("at most 8"), std::string::npos) << err.what();
  }
  faults.blurSigma = 85;
  EXPECT_THROW(TagScene(kTexture, kTagSize, CameraSettings(), faults), std::invalid_argument);
  EXPECT_THROW(faults.validate(CameraSettings()), std::invalid_argument);
  EXPECT_NO_THROW(faults.validate()) << "without a camera, any blur_sigma >= 0 is a valid value";
}

TEST(TagScene, CameraSidesOutsideTheDetectorsRangeAreRefused)
{
  const auto refusal = [](unsigned int width, unsigned int height) -> std::string {
    CameraSettings camera;
    camera.width = width;
    camera.height = height;
    try {
      camera.validate();
    } catch (const std::invalid_argument &err) {
      return err.what();
    }
    return "";
  };
  EXPECT_EQ(refusal(TagDetector::kMaxImageSide, 16), "");
  EXPECT_EQ(refusal(16, TagDetector::kMaxImageSide), "");
  for (const auto &[width, height, key] : {std::make_tuple(32768u, 480u, "camera.width"),
                                           std::make_tuple(640u, 32768u, "camera.height"),
                                           std::make_tuple(15u, 480u, "camera.width"),
                                           std::make_tuple(640u, 0u, "camera.height")}) {
    const std::string message = refusal(width, height);
    EXPECT_NE(message.find(key), std::string::npos) << width << "x" << height << ": " << message;
    EXPECT_NE(message.find("[16, 32767]"), std::string::npos) << message;
  }
}
