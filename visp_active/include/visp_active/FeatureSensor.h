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
  /*! \param rate frames per second; 0 reads the sensor at every control step. */
  explicit FeatureSensor(double rate = 0);
  virtual ~FeatureSensor() = default;
  /*! True when a frame is taken at control step k (period dt): the first step at or after each
      multiple of 1 / rate, so a 60 Hz camera on a 1 ms loop alternates 16 and 17 ms between frames. */
  bool frameDue(unsigned int k, double dt) const;
  /*! Measures the features at pose cMo (scenario point order); false when the target is not found. */
  virtual bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) = 0;
  /*! Where the controller expects the features at the next measurement (2N, normalized): its
      prediction from the last measurement and the twist. A camera may search there first; the
      default ignores it. */
  virtual void predict(const vpColVector &s) { (void)s; }
  /*! Nominal time between frames (s); 0 for a sensor read at every control step. */
  double period() const { return m_rate > 0 ? 1 / m_rate : 0; }
  /*! "geometric" or "image". */
  virtual std::string mode() const = 0;

private:
  double m_rate;
};

/*! Exact projection (geometric mode), at every control step or at a camera rate. */
class GeometricSensor : public FeatureSensor
{
public:
  explicit GeometricSensor(const Scenario &scenario, double rate = 0) : FeatureSensor(rate), m_scenario(scenario) {}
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
  ImageFaults faults;           //!< faults.noise_sigma, faults.blur_sigma, faults.seed
  double dropRate = 0;          //!< faults.drop_rate: probability that a frame is lost
  DetectorSettings detector;    //!< detector.*
  /*! Throws std::invalid_argument naming the key. */
  void validate() const;
};

/*!
  \class ImageSensor
  \brief The camera of image mode: renders the tag (TagScene) and detects it (TagDetector).

  Frames come at settings.rate (see FeatureSensor::frameDue). They are dropped at random with
  probability dropRate (seeded by faults.seed). The last frame and its corners are kept for display.
*/
class ImageSensor : public FeatureSensor
{
public:
  /*! Throws std::invalid_argument unless the scenario's points are the corners (-h,-h), (h,-h),
      (h,h), (-h,h) of a square in z = 0: the tag's black square, h half its width. */
  ImageSensor(const ImageSettings &settings, const Scenario &scenario);
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  std::string mode() const override { return "image"; }

  const ImageSettings &settings() const { return m_settings; }
  /*! The last rendered frame. */
  const vpImage<unsigned char> &image() const { return m_image; }
  /*! Detected corners of the last frame in pixels (empty when not detected or dropped). */
  const std::vector<vpImagePoint> &corners() const { return m_corners; }
  /*! Frames taken, and those in which the tag was found. */
  unsigned int frames() const { return m_frames; }
  unsigned int detections() const { return m_detections; }
  /*! Seconds spent rendering and detecting, summed over frames. */
  double renderSeconds() const { return m_renderSeconds; }
  double detectSeconds() const { return m_detectSeconds; }
  TagScene &scene() { return m_scene; }

private:
  ImageSettings m_settings;
  TagScene m_scene;
  TagDetector m_detector;
  vpImage<unsigned char> m_image;
  std::vector<vpImagePoint> m_corners;
  std::mt19937 m_dropRng;
  unsigned int m_frames = 0, m_detections = 0;
  double m_renderSeconds = 0, m_detectSeconds = 0;
};
} // namespace visp_active
