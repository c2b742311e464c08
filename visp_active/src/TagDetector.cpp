#include <visp_active/TagDetector.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <visp3/core/vpPixelMeterConversion.h>

namespace visp_active
{
constexpr unsigned int TagDetector::kCornerOrder[4];

void DetectorSettings::validate() const
{
  if (!(decimation >= 1) || !std::isfinite(decimation))
    throw std::invalid_argument("detector.decimation must be >= 1, got " + std::to_string(decimation));
  if (threads < 1)
    throw std::invalid_argument("detector.threads must be >= 1, got " + std::to_string(threads));
}

TagDetector::TagDetector(const vpCameraParameters &camera, const DetectorSettings &settings)
  : m_camera(camera), m_settings((settings.validate(), settings)),
    m_detector(std::make_unique<vpDetectorAprilTag>(vpDetectorAprilTag::TAG_36h11))
{
  m_detector->setAprilTagQuadDecimate(static_cast<float>(settings.decimation));
  m_detector->setAprilTagNbThreads(settings.threads);
}

unsigned int TagDetector::minImageSide(double decimation)
{
  // The library decimates a side n to 1 + (n - 1) / floor(d) pixels (2 n / 3 for d = 1.5): at least
  // 4 when n >= 4 ceil(d).
  return 4 * static_cast<unsigned int>(std::min(std::ceil(decimation), double(kMaxImageSide)));
}

bool TagDetector::detect(const vpImage<unsigned char> &I, vpColVector &s, std::vector<vpImagePoint> &corners)
{
  if (I.getWidth() > kMaxImageSide || I.getHeight() > kMaxImageSide)
    throw std::invalid_argument("TagDetector: the AprilTag detector takes images of at most " +
                                std::to_string(kMaxImageSide) + " pixels a side, got " + std::to_string(I.getWidth()) +
                                "x" + std::to_string(I.getHeight()));
  const unsigned int smallest = minImageSide(m_settings.decimation);
  if (I.getWidth() < smallest || I.getHeight() < smallest || !m_detector->detect(I))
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
      corners[p] = vpImagePoint(polygon[c].get_i() - 0.5, polygon[c].get_j() - 0.5); // AprilTag -> ViSP centres
      vpPixelMeterConversion::convertPoint(m_camera, corners[p], s[2 * p], s[2 * p + 1]);
    }
    return true;
  }
  return false;
}
} // namespace visp_active
