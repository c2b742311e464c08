/*!
  \file FeatureSensor.h
  \brief Where the point features come from: exact projection every step, or a camera.
*/
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpRect.h>

#include <visp_active/Scenario.h>
#include <visp_active/TagDetector.h>
#include <visp_active/TagScene.h>

namespace visp_active
{
/*!
  \class FeatureSensor
  \brief A sensor sampled by the control loop: at control step k it may deliver a measurement.
*/
class FeatureSensor
{
public:
  /*! \param rate frames per second; 0 reads the sensor at every control step. \param latency
      seconds from a frame's exposure to its arrival at the controller (>= 0). */
  explicit FeatureSensor(double rate = 0, double latency = 0);
  virtual ~FeatureSensor() = default;
  /*! True when a frame is taken at control step k (period dt): the first step at or after each
      multiple of 1 / rate, so a 60 Hz camera on a 1 ms loop alternates 16 and 17 ms between frames. */
  bool frameDue(unsigned int k, double dt) const;
  /*! The same for a loop whose periods vary: a frame is due at the step at time t, the previous
      one having been at tPrevious, when a multiple of 1 / rate lies in (tPrevious, t]. */
  bool frameDueAt(double tPrevious, double t) const;
  /*! Measures the features at pose cMo (scenario point order); false when the target is not found. */
  virtual bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) = 0;
  /*! Where the controller expects the features at the next measurement (2N, normalized): its
      prediction from the last measurement and the twist. A camera may search there first; the
      default ignores it. */
  virtual void predict(const vpColVector &s) { (void)s; }
  /*! Nominal time between frames (s); 0 for a sensor read at every control step. */
  double period() const { return m_rate > 0 ? 1 / m_rate : 0; }
  /*! Seconds from a frame's exposure to its arrival (camera.latency): the loop delivers it that
      much later, stamped with its exposure time. */
  double latency() const { return m_latency; }
  /*! "geometric" or "image". */
  virtual std::string mode() const = 0;

private:
  double m_rate, m_latency;
};

/*! Exact projection (geometric mode), at every control step or at a camera rate. */
class GeometricSensor : public FeatureSensor
{
public:
  /*! \param rate frames per second (0: every control step), \param latency see FeatureSensor. */
  explicit GeometricSensor(const Scenario &scenario, double rate = 0, double latency = 0)
    : FeatureSensor(rate, latency), m_scenario(scenario)
  {
  }
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  std::string mode() const override { return "geometric"; }

private:
  Scenario m_scenario;
  vpColVector m_chi;
};

/*! Settings of image mode (TOML sections camera, faults, detector; target.texture). */
struct ImageSettings {
  std::string texture;          //!< target.texture: the tag PNG (data/tag36h11_0.png)
  CameraSettings camera;        //!< camera.*
  double rate = 60;             //!< camera.rate: frames per second
  double latency = 0;           //!< camera.latency: seconds from a frame's exposure to its arrival
  ImageFaults faults;           //!< faults.noise_sigma, faults.blur_sigma, faults.seed
  double dropRate = 0;          //!< faults.drop_rate: probability that a frame is lost
  DetectorSettings detector;    //!< detector.*
  /*! Search each frame first in the window around the corners the controller predicts
      (ImageSensor::predict), in the whole image when the tag is not there; false: always the whole
      image, as the benchmarks' comparison figure does (detector.search_window). */
  bool searchWindow = true;
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
};

/*!
  \class ImageSensor
  \brief The camera of image mode: renders the tag (TagScene) and detects it (TagDetector).

  Frames come at settings.rate (see FeatureSensor::frameDue). They are dropped at random with
  probability dropRate (seeded by faults.seed). The last frame and its corners are kept for display.

  With settings.searchWindow, a frame that follows predict() is searched first in the predicted
  corners' bounding box widened by kWindowMargin times its larger side on each side, at the
  decimation TagDetector::decimationFor() allows for the predicted cells (at least
  detector.decimation); then, if the tag is not found there, in the whole image at
  detector.decimation. A prediction serves the next frame only.
*/
class ImageSensor : public FeatureSensor
{
public:
  /*! Throws std::invalid_argument unless the scenario's points are the corners (-h,-h), (h,-h),
      (h,h), (-h,h) of a square in z = 0: the tag's black square, h half its width. */
  ImageSensor(const ImageSettings &settings, const Scenario &scenario);
  /*! Renders the view from cMo, then detects the tag (in the predicted window first). */
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  /*! Sets the window searched first at the next frame from the predicted features s (8,
      normalized, scenario order); throws std::invalid_argument for another size. */
  void predict(const vpColVector &s) override;
  std::string mode() const override { return "image"; }

  const ImageSettings &settings() const { return m_settings; }
  /*! The last rendered frame. */
  const vpImage<unsigned char> &image() const { return m_image; }
  /*! Detected corners of the last frame in pixels (empty when not detected or dropped). */
  const std::vector<vpImagePoint> &corners() const { return m_corners; }
  /*! Frames taken, and those in which the tag was found. */
  unsigned int frames() const { return m_frames; }
  unsigned int detections() const { return m_detections; }
  /*! Frames in which the tag was found in the predicted window, without searching the whole image. */
  unsigned int windowDetections() const { return m_windowDetections; }
  /*! The window the next frame searches first (pixels); empty when there is none. */
  const vpRect &window() const { return m_window; }
  /*! The decimation of the next frame's window search. */
  double windowDecimation() const { return m_windowDecimation; }
  /*! Seconds spent rendering and detecting, summed over frames. */
  double renderSeconds() const { return m_renderSeconds; }
  double detectSeconds() const { return m_detectSeconds; }
  /*! The rendered scene. */
  TagScene &scene() { return m_scene; }

  /*! Margin of the search window on each side, as a fraction of the predicted corners' bounding
      box's larger side: the tag's white border (2 cells of 8, 0.25) holds all of it when the
      prediction is right, and the prediction errs by less than 0.1 of the tag's side over the
      paper's cases at 30 and 60 Hz, 30 % of the frames dropped included. */
  static constexpr double kWindowMargin = 0.25;

private:
  ImageSettings m_settings;
  TagScene m_scene;
  TagDetector m_detector;
  vpImage<unsigned char> m_image;
  std::vector<vpImagePoint> m_corners;
  std::mt19937 m_dropRng;
  vpRect m_window;
  double m_windowDecimation = 1;
  unsigned int m_frames = 0, m_detections = 0, m_windowDetections = 0;
  double m_renderSeconds = 0, m_detectSeconds = 0;
};
} // namespace visp_active
