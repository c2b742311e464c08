#include <visp_active/core/Checks.h>
#include <visp_active/core/TargetPoints.h>
#include <visp_active/vision/ImageSensor.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace visp_active
{
void ImageSettings::validate() const
{
  camera.validate();
  faults.validate(camera);
  detector.validate();
  requirePositive(rate, "camera.rate");
  if (!(dropRate >= 0 && dropRate < 1))
    throw std::invalid_argument("faults.drop_rate must lie in [0, 1), got " + formatNumber(dropRate));
  if (texture.empty())
    throw std::invalid_argument("target.texture: no tag texture given");
}

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

double tagSizeOf(const vpMatrix &points)
{
  const double size = squareSide(points);
  if (!(size > 0))
    throw std::invalid_argument("target.points: image mode renders the AprilTag, so the points must be the corners "
                                "(-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0) of its black square");
  return size;
}
} // namespace

ImageSensor::ImageSensor(const ImageSettings &settings, const vpMatrix &points)
  : FeatureSensor((settings.validate(), settings.rate)), m_settings(settings),
    m_scene(settings.texture, tagSizeOf(points), settings.camera, settings.faults),
    m_detector(settings.camera.parameters(), settings.detector), m_dropRng(settings.faults.seed + 1)
{
}

void ImageSensor::predict(const vpColVector &s)
{
  if (s.size() != 8)
    throw std::invalid_argument("ImageSensor::predict: expected the 8 features of the tag's corners, got " +
                                std::to_string(s.size()));
  if (!m_settings.searchWindow || !std::all_of(s.data, s.data + s.size(), [](double x) { return std::isfinite(x); }))
    return;
  const vpCameraParameters camera = m_settings.camera.parameters();
  vpImagePoint corner[4];
  double left = kInf, right = -kInf, top = kInf, bottom = -kInf;
  for (unsigned int p = 0; p < 4; ++p) {
    vpMeterPixelConversion::convertPoint(camera, s[2 * p], s[2 * p + 1], corner[p]);
    left = std::min(left, corner[p].get_u());
    right = std::max(right, corner[p].get_u());
    top = std::min(top, corner[p].get_v());
    bottom = std::max(bottom, corner[p].get_v());
  }
  double shortestEdge = kInf;
  for (unsigned int p = 0; p < 4; ++p)
    shortestEdge = std::min(shortestEdge, vpImagePoint::distance(corner[p], corner[(p + 1) % 4]));
  const double margin = kWindowMargin * std::max(right - left, bottom - top);
  m_window = vpRect(vpImagePoint(top - margin, left - margin), vpImagePoint(bottom + margin, right + margin));
  m_windowDecimation =
      std::max(m_settings.detector.decimation, TagDetector::decimationFor(shortestEdge / TagScene::kTagCells));
}

bool ImageSensor::measure(const vpHomogeneousMatrix &cMo, vpColVector &s)
{
  ++m_frames;
  m_corners.clear();
  const vpRect window = m_window;
  m_window = vpRect();
  const auto t0 = std::chrono::steady_clock::now();
  m_scene.render(cMo, m_image);
  const auto t1 = std::chrono::steady_clock::now();
  m_renderSeconds += std::chrono::duration<double>(t1 - t0).count();
  if (m_settings.dropRate > 0 && std::uniform_real_distribution<double>(0, 1)(m_dropRng) < m_settings.dropRate)
    return false;
  const bool inWindow = window.getArea() > 0 && m_detector.detect(m_image, window, m_windowDecimation, s, m_corners);
  const bool found = inWindow || m_detector.detect(m_image, s, m_corners);
  m_detectSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  m_detections += found ? 1 : 0;
  m_windowDetections += inWindow ? 1 : 0;
  return found;
}
} // namespace visp_active
