/*!
  \file CameraSettings.h
  \brief The camera's intrinsics and image size: what the servo keeps in view, what image mode renders.
*/
#pragma once

#include <visp3/core/vpCameraParameters.h>

namespace visp_active
{
/*! Camera intrinsics and image size (TOML section [camera]; no distortion). */
struct CameraSettings {
  unsigned int width = 640;  //!< camera.width (pixels)
  unsigned int height = 480; //!< camera.height
  double px = 800;           //!< camera.px: focal length in pixels, x
  double py = 800;           //!< camera.py
  double u0 = 320;           //!< camera.u0: principal point (pixels)
  double v0 = 240;           //!< camera.v0
  /*! The intrinsics as ViSP's camera model. */
  vpCameraParameters parameters() const { return vpCameraParameters(px, py, u0, v0); }
  /*! Throws std::invalid_argument naming the key ("camera.px", ...); width and height must lie in
      [16, kMaxSide], and at most kMaxPixels in all. */
  void validate() const;
  /*! The largest side of an image (pixels): the AprilTag library's (apriltag_quad_thresh asserts
      side < 32768), whose detector image mode runs. */
  static constexpr unsigned int kMaxSide = 32767;
  /*! The most pixels a frame may have (64 Mpx): a frame and the renderer's buffers take about 9
      bytes a pixel, so the detector's largest side squared (1 Gpx) would need 9 GB. */
  static constexpr double kMaxPixels = 67108864;
};
} // namespace visp_active
