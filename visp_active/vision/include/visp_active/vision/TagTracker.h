/*!
  \file TagTracker.h
  \brief The tag detector with the controller's prediction: each frame searched first where the
  corners are expected, then in the whole image.
*/
#pragma once

#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpRect.h>

#include <visp_active/vision/TagDetector.h>

namespace visp_active
{
/*!
  \class TagTracker
  \brief Finds the tag in a camera's frames (TagDetector), searching each frame first around the
  corners the controller predicts: the detection step of ImageSensor, for a rendered frame, and of
  SequenceReplay, for a recorded one; a real camera's loop can use it the same way.

  With searchWindow, a frame that follows predict() is searched first in the predicted corners'
  bounding box widened by kWindowMargin times its larger side on each side, at the decimation
  TagDetector::decimationFor() allows for the predicted cells (at least detector.decimation);
  then, if the tag is not found there, in the whole image at detector.decimation. A prediction
  serves the next frame only.
*/
class TagTracker
{
public:
  /*! \param camera the intrinsics the features are normalized with, \param settings the
      detector's (DetectorSettings::validate), \param searchWindow false: every frame is searched
      whole. Throws std::invalid_argument for bad settings. */
  TagTracker(const vpCameraParameters &camera, const DetectorSettings &settings = DetectorSettings(),
             bool searchWindow = true);

  /*! Sets the window searched first in the next frame from the predicted features s (8,
      normalized, scenario order); throws std::invalid_argument for another size. Non-finite
      features leave no window. */
  void predict(const vpColVector &s);
  /*! Detects the tag in \p I, in the predicted window first, and consumes the prediction. On
      success fills s (8: normalized, scenario order) and corners() and returns true. */
  bool track(const vpImage<unsigned char> &I, vpColVector &s);
  /*! The next frame is lost (a dropped frame): consumes the prediction and clears corners(). */
  void drop();

  /*! Detected corners of the last frame in pixels, scenario order (empty when not detected). */
  const std::vector<vpImagePoint> &corners() const { return m_corners; }
  /*! The window the next frame searches first (pixels); empty when there is none. */
  const vpRect &window() const { return m_window; }
  /*! The decimation of the next frame's window search. */
  double windowDecimation() const { return m_windowDecimation; }
  /*! True when frames are searched in the predicted window first. */
  bool searchWindow() const { return m_searchWindow; }
  /*! Frames given to track(). */
  unsigned int frames() const { return m_frames; }
  /*! Frames in which the tag was found. */
  unsigned int detections() const { return m_detections; }
  /*! Frames in which the tag was found in the predicted window, without searching the whole image. */
  unsigned int windowDetections() const { return m_windowDetections; }
  /*! Seconds spent detecting, summed over frames. */
  double detectSeconds() const { return m_detectSeconds; }

  /*! Margin of the search window on each side, as a fraction of the predicted corners' bounding
      box's larger side: the tag's white border (2 cells of 8, 0.25) holds all of it when the
      prediction is right, and the prediction errs by less than 0.1 of the tag's side over the
      paper's cases at 30 and 60 Hz, 30 % of the frames dropped included. */
  static constexpr double kWindowMargin = 0.25;

private:
  vpCameraParameters m_camera;
  DetectorSettings m_settings;
  bool m_searchWindow;
  TagDetector m_detector;
  std::vector<vpImagePoint> m_corners;
  vpRect m_window;
  double m_windowDecimation = 1;
  unsigned int m_frames = 0, m_detections = 0, m_windowDetections = 0;
  double m_detectSeconds = 0;
};
} // namespace visp_active
