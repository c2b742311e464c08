#include <visp_active/internal/Checks.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/vision/ImageSensor.h>

#include <visp_active/internal/NewFile.h>

#include <opencv2/core/mat.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace visp_active
{
void ImageSettings::validate() const
{
  faults.validate();
  detector.validate();
  requirePositive(rate, "camera.rate");
  if (!(dropRate >= 0 && dropRate < 1))
    throw std::invalid_argument("faults.drop_rate must lie in [0, 1), got " + formatNumber(dropRate));
  if (texture.empty())
    throw std::invalid_argument("target.texture: no tag texture given");
}

void ImageSettings::validate(const CameraSettings &camera) const
{
  validate();
  camera.validate();
  faults.validate(camera);
}

namespace
{
double tagSizeOf(const vpMatrix &points)
{
  const double size = squareSide(points);
  if (!(size > 0))
    throw std::invalid_argument("target.points: image mode renders the AprilTag, so the points must be the corners "
                                "(-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0) of its black square");
  return size;
}
} // namespace

ImageSensor::ImageSensor(const ImageSettings &settings, const CameraSettings &camera, const vpMatrix &points)
  : FeatureSensor((settings.validate(camera), settings.rate)), m_settings(settings), m_points(points),
    m_scene(settings.texture, tagSizeOf(points), camera, settings.faults),
    m_tracker(camera.parameters(), settings.detector, settings.searchWindow), m_dropRng(settings.faults.seed + 1)
{
}

void ImageSensor::predict(const vpColVector &s)
{
  if (s.size() != 8)
    throw std::invalid_argument("ImageSensor::predict: expected the 8 features of the tag's corners, got " +
                                std::to_string(s.size()));
  m_tracker.predict(s);
}

bool ImageSensor::measure(const vpHomogeneousMatrix &cMo, vpColVector &s)
{
  ++m_frames;
  const auto t0 = std::chrono::steady_clock::now();
  m_scene.render(cMo, m_image);
  m_renderSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m_dropped = m_settings.dropRate > 0 && std::uniform_real_distribution<double>(0, 1)(m_dropRng) < m_settings.dropRate;
  if (m_dropped) {
    m_tracker.drop();
    return false;
  }
  return m_tracker.track(m_image, s);
}

double ImageSensor::errorFloor(const vpHomogeneousMatrix &cdMo) const
{
  ImageSettings each = m_settings;
  each.dropRate = 0;
  ImageSensor probe(each, camera(), m_points);
  vpColVector s, sTrue, chi;
  if (projectPoints(m_points, cdMo, sTrue, chi) >= 0)
    return std::numeric_limits<double>::quiet_NaN();
  const double pixel = 1 / camera().parameters().get_px(), depth = chi.size() / chi.sum(); // the mean 1 / chi
  std::mt19937 rng(m_settings.faults.seed + 2);
  std::uniform_real_distribution<double> within(-1, 1);
  double squares = 0;
  unsigned int seen = 0;
  for (unsigned int k = 0; k < kFloorViews; ++k) {
    const double t[3] = {within(rng), within(rng), within(rng)}, r[3] = {within(rng), within(rng), within(rng)};
    const vpHomogeneousMatrix near(vpTranslationVector(t[0] * depth * pixel, t[1] * depth * pixel, t[2] * depth * pixel),
                                   vpThetaUVector(r[0] * pixel, r[1] * pixel, r[2] * pixel));
    const vpHomogeneousMatrix cMo = near * cdMo;
    if (projectPoints(m_points, cMo, sTrue, chi) >= 0)
      continue;
    if (m_settings.searchWindow)
      probe.predict(sTrue); // searched as a run searches, around a prediction (here exact)
    if (!probe.measure(cMo, s))
      continue;
    squares += (s - sTrue).sumSquare();
    ++seen;
  }
  return seen ? std::sqrt(squares / seen) : std::numeric_limits<double>::quiet_NaN();
}

bool ImageSensor::writeFrame(const std::string &path) const
{
  if (m_frames == 0 || m_dropped)
    return false;
  // encoded in memory, then written by the recording's one writer: a full disk is its errno, said
  // once (ViSP's writers through libpng print libpng's own lines first, stb's does not check them)
  const bool png = path.size() >= 4 && path.compare(path.size() - 4, 4, ".png") == 0;
  const cv::Mat grey(static_cast<int>(m_image.getHeight()), static_cast<int>(m_image.getWidth()), CV_8UC1,
                     m_image.bitmap);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(png ? ".png" : ".pgm", grey, bytes))
    throw std::system_error(EIO, std::generic_category(), path);
  writeNewRecordingFile(path, std::string(bytes.begin(), bytes.end()));
  return true;
}
} // namespace visp_active
