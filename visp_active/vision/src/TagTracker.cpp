#include <visp_active/vision/TagScene.h>
#include <visp_active/vision/TagTracker.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace visp_active
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
} // namespace

TagTracker::TagTracker(const vpCameraParameters &camera, const DetectorSettings &settings, bool searchWindow)
  : m_camera(camera), m_settings(settings), m_searchWindow(searchWindow), m_detector(camera, settings)
{
}

void TagTracker::predict(const vpColVector &s)
{
  if (s.size() != 8)
    throw std::invalid_argument("TagTracker::predict: expected the 8 features of the tag's corners, got " +
                                std::to_string(s.size()));
  if (!m_searchWindow || !std::all_of(s.data, s.data + s.size(), [](double x) { return std::isfinite(x); }))
    return;
  vpImagePoint corner[4];
  double left = kInf, right = -kInf, top = kInf, bottom = -kInf;
  for (unsigned int p = 0; p < 4; ++p) {
    vpMeterPixelConversion::convertPoint(m_camera, s[2 * p], s[2 * p + 1], corner[p]);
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
  m_windowDecimation = std::max(m_settings.decimation, TagDetector::decimationFor(shortestEdge / TagScene::kTagCells));
}

void TagTracker::drop()
{
  m_corners.clear();
  m_window = vpRect();
}

bool TagTracker::track(const vpImage<unsigned char> &I, vpColVector &s)
{
  ++m_frames;
  m_corners.clear();
  const vpRect window = m_window;
  m_window = vpRect();
  const auto t0 = std::chrono::steady_clock::now();
  const bool inWindow = window.getArea() > 0 && m_detector.detect(I, window, m_windowDecimation, s, m_corners);
  const bool found = inWindow || m_detector.detect(I, s, m_corners);
  m_detectSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m_detections += found ? 1 : 0;
  m_windowDetections += inWindow ? 1 : 0;
  return found;
}
} // namespace visp_active
