#include <visp_active/FeatureSensor.h>
#include <visp_active/SecondOrderIbvs.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace visp_active
{
FeatureSensor::FeatureSensor(double rate) : m_rate(rate)
{
  if (!(rate >= 0) || !std::isfinite(rate))
    throw std::invalid_argument("camera.rate must be positive (or 0: every control step), got " + std::to_string(rate));
}

bool FeatureSensor::frameDue(unsigned int k, double dt) const
{
  if (m_rate <= 0 || k == 0)
    return true;
  // 1e-9: k dt r lands on an integer in exact arithmetic; keep floating-point rounding from missing it
  return std::floor(k * dt * m_rate + 1e-9) > std::floor((k - 1) * dt * m_rate + 1e-9);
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
  if (!(dropRate >= 0 && dropRate < 1))
    throw std::invalid_argument("faults.drop_rate must lie in [0, 1), got " + std::to_string(dropRate));
  if (texture.empty())
    throw std::invalid_argument("target.texture: no tag texture given");
}

namespace
{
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
  : FeatureSensor((settings.validate(), settings.rate)), m_settings(settings),
    m_scene(settings.texture, tagSizeOf(scenario), settings.camera, settings.faults),
    m_detector(settings.camera.parameters(), settings.detector), m_dropRng(settings.faults.seed + 1)
{
}

bool ImageSensor::measure(const vpHomogeneousMatrix &cMo, vpColVector &s)
{
  ++m_frames;
  m_corners.clear();
  const auto t0 = std::chrono::steady_clock::now();
  m_scene.render(cMo, m_image);
  const auto t1 = std::chrono::steady_clock::now();
  m_renderSeconds += std::chrono::duration<double>(t1 - t0).count();
  if (m_settings.dropRate > 0 && std::uniform_real_distribution<double>(0, 1)(m_dropRng) < m_settings.dropRate)
    return false;
  const bool found = m_detector.detect(m_image, s, m_corners);
  m_detectSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  m_detections += found ? 1 : 0;
  return found;
}
} // namespace visp_active
