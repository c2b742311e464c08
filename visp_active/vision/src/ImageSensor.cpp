#include <visp_active/internal/Checks.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/vision/ImageSensor.h>

#include <visp3/core/vpException.h>
#include <visp3/io/vpImageIo.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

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
  : FeatureSensor((settings.validate(camera), settings.rate)), m_settings(settings),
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

bool ImageSensor::writeFrame(const std::string &path) const
{
  if (m_frames == 0 || m_dropped)
    return false;
  errno = 0;
  try {
    vpImageIo::write(m_image, path);
  } catch (const vpException &) { // ViSP's message does not name the file; errno says what failed
    throw std::system_error(errno ? errno : EIO, std::generic_category(), path);
  }
  return true;
}
} // namespace visp_active
