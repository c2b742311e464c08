/*!
  \file TagDetector.h
  \brief ViSP's AprilTag detector turned into the point features s of the scenario.
*/
#pragma once

#include <memory>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpRect.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include <visp_active/core/CameraSettings.h>

namespace visp_active
{
/*! Options of vpDetectorAprilTag. */
struct DetectorSettings {
  double decimation = 1; //!< detector.decimation: quad decimation (1 = full resolution)
  int threads = 1;       //!< detector.threads
  /*! The most detector threads: each is an OS thread the AprilTag library starts, and beyond the
      cores of any machine they only cost memory (100 000 aborted the process). */
  static constexpr int kMaxThreads = 64;
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
};

/*!
  \class TagDetector
  \brief Finds AprilTag 36h11 id 0 and returns its four corners as normalized features.

  Two conventions are settled here, once:
  - pixel centres: the AprilTag library puts the centre of pixel (i, j) at (j + 0.5, i + 0.5),
    ViSP (vpPixelMeterConversion, TagScene) at (j, i). Detected corners are moved by -0.5 pixel so
    that they carry no offset from the projected ground truth (tests/cpp/test_tag_detector.cpp
    measures it over many poses);
  - order: the detector lists the corners in its own fixed order, tied to the tag's code and so to
    the object frame; kCornerOrder maps it to the scenario's points (-h,-h), (h,-h), (h,h), (-h,h).

  The AprilTag library cannot take every image size: it thresholds the decimated image in 4 x 4
  tiles, reading out of bounds when a side has fewer than 4 decimated pixels, and asserts (aborting
  the process) on a side of 32768 or more. detect() answers false for the former (no tag fits
  there) and throws for the latter.
*/
class TagDetector
{
public:
  /*! Detector corner k is scenario point kCornerOrder[k]. */
  static constexpr unsigned int kCornerOrder[4] = {1, 0, 3, 2};
  /*! Largest image side the AprilTag library takes (CameraSettings::kMaxSide). */
  static constexpr unsigned int kMaxImageSide = CameraSettings::kMaxSide;

  /*! Throws std::invalid_argument for bad settings (see DetectorSettings::validate). */
  explicit TagDetector(const vpCameraParameters &camera, const DetectorSettings &settings = DetectorSettings());

  /*!
    Detects tag id 0 in I. On success fills s (8: x, y per point, normalized, scenario order) and
    corners (pixels, ViSP convention, scenario order) and returns true; returns false otherwise,
    and for an image with a side shorter than minImageSide(settings.decimation). Throws std::invalid_argument when a
    side exceeds kMaxImageSide.
  */
  bool detect(const vpImage<unsigned char> &I, vpColVector &s, std::vector<vpImagePoint> &corners);

  /*!
    Detects tag id 0 in the crop of I spanning window (vpRect's inclusive bounds, rounded outward
    to whole pixels, clipped to I) at quad decimation \p decimation; the corners are returned in
    I's pixels, as detect(I, s, corners) does. False when the tag is not found wholly inside the
    crop, or when the crop has a side shorter than minImageSide(decimation).
  */
  bool detect(const vpImage<unsigned char> &I, const vpRect &window, double decimation, vpColVector &s,
              std::vector<vpImagePoint> &corners);

  /*! Shortest image side the detector takes at a decimation: 4 decimated pixels, so 4 ceil(decimation). */
  static unsigned int minImageSide(double decimation);

  /*!
    The quad decimation that keeps the corners as accurate as at full resolution for a tag whose
    cells are \p cellPixels wide: the largest integer up to kMaxDecimation leaving a cell at least
    kMinDecimatedCell decimated pixels (1 below 2 kMinDecimatedCell). The corners are refined on the
    full-resolution image either way; with cells under about 1.5 decimated pixels the quads are
    missed or, worse, wrong by pixels (measured over distances of 0.3-4 m,
    tests/cpp/test_tag_detector.cpp checks the rule).
  */
  static double decimationFor(double cellPixels);

  /*! Smallest cell width, in decimated pixels, that decimationFor() leaves. */
  static constexpr double kMinDecimatedCell = 3;
  /*! Largest decimation decimationFor() answers. */
  static constexpr double kMaxDecimation = 4;

private:
  /*! Detection in J at a decimation, J's pixel (0, 0) being pixel (top, left) of the caller's image. */
  bool detectShifted(const vpImage<unsigned char> &J, unsigned int top, unsigned int left, double decimation,
                     vpColVector &s, std::vector<vpImagePoint> &corners);

  vpCameraParameters m_camera;
  DetectorSettings m_settings;
  std::unique_ptr<vpDetectorAprilTag> m_detector;
  vpImage<unsigned char> m_crop;
};
} // namespace visp_active
