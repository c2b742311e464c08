#include <visp_active/vision/TagDetector.h>
#include <visp_active/internal/Checks.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <visp3/core/vpPixelMeterConversion.h>

namespace visp_active
{
constexpr unsigned int TagDetector::kCornerOrder[4];

void DetectorSettings::validate() const
{
  if (!(decimation >= 1) || !std::isfinite(decimation))
    throw std::invalid_argument("detector.decimation must be >= 1, got " + formatNumber(decimation));
  if (threads < 1 || threads > kMaxThreads)
    throw std::invalid_argument("detector.threads must lie in [1, " + std::to_string(kMaxThreads) + "], got " +
                                std::to_string(threads));
}

TagDetector::TagDetector(const vpCameraParameters &camera, const DetectorSettings &settings)
  : m_camera(camera), m_settings((settings.validate(), settings)),
    m_detector(std::make_unique<vpDetectorAprilTag>(vpDetectorAprilTag::TAG_36h11))
{
  m_detector->setAprilTagNbThreads(settings.threads);
}

unsigned int TagDetector::minImageSide(double decimation)
{
  // The library decimates a side n to 1 + (n - 1) / floor(d) pixels (2 n / 3 for d = 1.5): at least
  // 4 when n >= 4 ceil(d).
  return 4 * static_cast<unsigned int>(std::min(std::ceil(decimation), double(kMaxImageSide)));
}

double TagDetector::decimationFor(double cellPixels)
{
  const double d = std::floor(cellPixels / kMinDecimatedCell);
  return d >= 1 ? std::min(d, kMaxDecimation) : 1; // also for NaN
}

bool TagDetector::detect(const vpImage<unsigned char> &I, vpColVector &s, std::vector<vpImagePoint> &corners)
{
  return detectShifted(I, 0, 0, m_settings.decimation, s, corners);
}

bool TagDetector::detect(const vpImage<unsigned char> &I, const vpRect &window, double decimation, vpColVector &s,
                         std::vector<vpImagePoint> &corners)
{
  if (!(decimation >= 1) || !std::isfinite(decimation))
    throw std::invalid_argument("TagDetector: the decimation must be >= 1, got " + formatNumber(decimation));
  if (!std::isfinite(window.getLeft() + window.getRight() + window.getTop() + window.getBottom()))
    return false;
  const double left = std::max(0.0, std::floor(window.getLeft())), top = std::max(0.0, std::floor(window.getTop())),
               right = std::min(I.getWidth() - 1.0, std::ceil(window.getRight())),
               bottom = std::min(I.getHeight() - 1.0, std::ceil(window.getBottom()));
  if (!(std::min(right - left, bottom - top) + 1 >= minImageSide(decimation)))
    return false; // also for a window outside I
  const auto j0 = static_cast<unsigned int>(left), i0 = static_cast<unsigned int>(top);
  const auto width = static_cast<unsigned int>(right - left) + 1, height = static_cast<unsigned int>(bottom - top) + 1;
  m_crop.resize(height, width, false);
  for (unsigned int i = 0; i < height; ++i)
    std::memcpy(m_crop[i], I[i0 + i] + j0, width);
  return detectShifted(m_crop, i0, j0, decimation, s, corners);
}

bool TagDetector::detectShifted(const vpImage<unsigned char> &J, unsigned int top, unsigned int left,
                                double decimation, vpColVector &s, std::vector<vpImagePoint> &corners)
{
  if (J.getWidth() > kMaxImageSide || J.getHeight() > kMaxImageSide)
    throw std::invalid_argument("TagDetector: the AprilTag detector takes images of at most " +
                                std::to_string(kMaxImageSide) + " pixels a side, got " + std::to_string(J.getWidth()) +
                                "x" + std::to_string(J.getHeight()));
  if (J.getWidth() < minImageSide(decimation) || J.getHeight() < minImageSide(decimation))
    return false;
  m_detector->setAprilTagQuadDecimate(static_cast<float>(decimation));
  if (!m_detector->detect(J))
    return false;
  const std::vector<int> ids = m_detector->getTagsId();
  for (size_t k = 0; k < m_detector->getNbObjects(); ++k) {
    if (ids[k] != 0)
      continue;
    const std::vector<vpImagePoint> polygon = m_detector->getPolygon(k);
    if (polygon.size() != 4)
      return false;
    s.resize(8, false);
    corners.assign(4, vpImagePoint());
    for (unsigned int c = 0; c < 4; ++c) {
      const unsigned int p = kCornerOrder[c];
      // AprilTag -> ViSP centres, and from J's pixels to the caller's
      corners[p] = vpImagePoint(polygon[c].get_i() - 0.5 + top, polygon[c].get_j() - 0.5 + left);
      vpPixelMeterConversion::convertPoint(m_camera, corners[p], s[2 * p], s[2 * p + 1]);
    }
    return true;
  }
  return false;
}
} // namespace visp_active
