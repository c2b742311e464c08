#include <visp_active/FeatureSensor.h>
#include <visp_active/Checks.h>
#include <visp_active/SecondOrderIbvs.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace visp_active
{
FeatureSensor::FeatureSensor(double rate, double latency) : m_rate(rate), m_latency(latency)
{
  if (!(rate >= 0) || !std::isfinite(rate))
    throw std::invalid_argument("camera.rate must be positive (or 0: every control step), got " + formatNumber(rate));
  if (!(latency >= 0) || !std::isfinite(latency))
    throw std::invalid_argument("camera.latency must be a time >= 0 (s), got " + formatNumber(latency));
}

bool FeatureSensor::frameDue(unsigned int k, double dt) const
{
  if (m_rate <= 0 || k == 0)
    return true;
  return frameDueAt((k - 1) * dt, k * dt);
}

bool FeatureSensor::frameDueAt(double tPrevious, double t) const
{
  if (m_rate <= 0)
    return true;
  // 1e-9: t r lands on an integer in exact arithmetic; keep floating-point rounding from missing it
  return std::floor(t * m_rate + 1e-9) > std::floor(tPrevious * m_rate + 1e-9);
}

bool GeometricSensor::measure(const vpHomogeneousMatrix &cMo, vpColVector &s)
{
  return m_scenario.project(cMo, s, m_chi) < 0;
}

void ImageSettings::validate() const
{
  camera.validate();
  faults.validate(camera);
  detector.validate();
  requirePositive(rate, "camera.rate");
  if (!(latency >= 0) || !std::isfinite(latency))
    throw std::invalid_argument("camera.latency must be a time >= 0 (s), got " + formatNumber(latency));
  if (!(dropRate >= 0 && dropRate < 1))
    throw std::invalid_argument("faults.drop_rate must lie in [0, 1), got " + formatNumber(dropRate));
  if (texture.empty())
    throw std::invalid_argument("target.texture: no tag texture given");
}

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

double tagSizeOf(const Scenario &scenario)
{
  const vpMatrix &P = scenario.points;
  const double size = P.getRows() == 4 && P.getCols() == 3 ? 2 * P[1][0] : 0;
  bool square = size > 0;
  if (square) {
    const vpMatrix expected = Scenario::squareCorners(size);
    for (unsigned int i = 0; square && i < P.size(); ++i)
      square = std::abs(P.data[i] - expected.data[i]) < 1e-9;
  }
  if (!square)
    throw std::invalid_argument("target.points: image mode renders the AprilTag, so the points must be the corners "
                                "(-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0) of its black square");
  return size;
}
} // namespace

ImageSensor::ImageSensor(const ImageSettings &settings, const Scenario &scenario)
  : FeatureSensor((settings.validate(), settings.rate), settings.latency), m_settings(settings),
    m_scene(settings.texture, tagSizeOf(scenario), settings.camera, settings.faults),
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
