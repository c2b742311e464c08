/*!
  \file ImageSensor.h
  \brief The camera of image mode: the tag rendered (TagScene), then detected (TagDetector).
*/
#pragma once

#include <random>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpRect.h>

#include <visp_active/core/FeatureSensor.h>
#include <visp_active/vision/TagDetector.h>
#include <visp_active/vision/TagTracker.h>
#include <visp_active/vision/TagScene.h>

namespace visp_active
{
/*! Settings of image mode (TOML sections faults, detector; target.texture, camera.rate). The
    camera's intrinsics and image, [camera], are the scenario's (ServoSettings::camera): the servo
    keeps the features in that image in both modes. */
struct ImageSettings {
  std::string texture;          //!< target.texture: the tag PNG (data/tag36h11_0.png)
  double rate = 60;             //!< camera.rate: frames per second
  ImageFaults faults;           //!< faults.noise_sigma, faults.blur_sigma, faults.seed
  double dropRate = 0;          //!< faults.drop_rate: probability that a frame is lost
  DetectorSettings detector;    //!< detector.*
  /*! Search each frame first in the window around the corners the controller predicts
      (ImageSensor::predict, TagTracker), in the whole image when the tag is not there; false: always the whole
      image, as the benchmarks' comparison figure does (detector.search_window). */
  bool searchWindow = true;
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
  /*! validate(), and the camera (CameraSettings::validate) and the faults' blur against its image. */
  void validate(const CameraSettings &camera) const;
};

/*!
  \class ImageSensor
  \brief The camera of image mode: renders the tag (TagScene) and detects it (TagTracker: in the
  window the controller predicted first, then in the whole image).

  Frames come at settings.rate (see FeatureSensor::frameDue). They are dropped at random with
  probability dropRate (seeded by faults.seed). The last frame and its corners are kept for display.
*/
class ImageSensor : public FeatureSensor
{
public:
  /*! \param settings the faults and the detector (ImageSettings::validate), \param camera the
      camera's intrinsics and image (the scenario's, ServoSettings::camera), \param points the
      target's points (Scenario::points, one a row). Throws std::invalid_argument unless they are
      the four corners of a square (Scenario's default target.points), the tag's black square. */
  ImageSensor(const ImageSettings &settings, const CameraSettings &camera, const vpMatrix &points);
  /*! Renders the view from cMo, then detects the tag (TagTracker::track); false for a dropped frame. */
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  /*! Sets the window searched first at the next frame from the predicted features s (8,
      normalized, scenario order; TagTracker::predict); throws std::invalid_argument for another size. */
  void predict(const vpColVector &s) override;
  /*! Writes the last frame to \p path (PNG or PGM by its extension); false for a dropped frame or
      before the first. Throws std::system_error (its errno, \p path its what_arg) when it cannot be written. */
  bool writeFrame(const std::string &path) const override;
  /*! The detector's floor at the goal: the RMS norm of the detected corners' error against their
      projection, over kFloorViews views each within a pixel of \p cdMo (translations up to
      Z / px, rotations up to 1 / px rad about each axis: the sub-pixel phases a converged servo
      meets), rendered and detected by a sensor of its own with these settings (no frame dropped;
      with searchWindow, each view searched around its exact projection), so that this sensor's
      state is untouched. Seeded by
      faults.seed: the same settings give the same floor. NaN when no view is detected. */
  double errorFloor(const vpHomogeneousMatrix &cdMo) const override;
  /*! Views errorFloor() averages over (32: the RMS of 8 coordinates to about 4 %). */
  static constexpr unsigned int kFloorViews = 32;
  std::string mode() const override { return "image"; }

  /*! The settings it was built with. */
  const ImageSettings &settings() const { return m_settings; }
  /*! The camera it renders and detects with. */
  const CameraSettings &camera() const { return m_scene.camera(); }
  /*! The last rendered frame. */
  const vpImage<unsigned char> &image() const { return m_image; }
  /*! Detected corners of the last frame in pixels (empty when not detected or dropped). */
  const std::vector<vpImagePoint> &corners() const { return m_tracker.corners(); }
  /*! Frames taken (dropped ones included). */
  unsigned int frames() const { return m_frames; }
  /*! Frames in which the tag was found. */
  unsigned int detections() const { return m_tracker.detections(); }
  /*! Frames in which the tag was found in the predicted window, without searching the whole image. */
  unsigned int windowDetections() const { return m_tracker.windowDetections(); }
  /*! The window the next frame searches first (pixels); empty when there is none. */
  const vpRect &window() const { return m_tracker.window(); }
  /*! The decimation of the next frame's window search. */
  double windowDecimation() const { return m_tracker.windowDecimation(); }
  /*! True when the last frame was dropped. */
  bool dropped() const { return m_dropped; }
  /*! Seconds spent rendering, summed over frames. */
  double renderSeconds() const { return m_renderSeconds; }
  /*! Seconds spent detecting, summed over frames. */
  double detectSeconds() const { return m_tracker.detectSeconds(); }
  /*! The rendered scene. */
  TagScene &scene() { return m_scene; }
  /*! The detection step. */
  const TagTracker &tracker() const { return m_tracker; }

  /*! TagTracker::kWindowMargin, the search window's margin. */
  static constexpr double kWindowMargin = TagTracker::kWindowMargin;

private:
  ImageSettings m_settings;
  vpMatrix m_points;
  TagScene m_scene;
  TagTracker m_tracker;
  vpImage<unsigned char> m_image;
  std::mt19937 m_dropRng;
  unsigned int m_frames = 0;
  bool m_dropped = false;
  double m_renderSeconds = 0;
};
} // namespace visp_active
