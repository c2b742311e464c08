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
  virtual ~FeatureSensor() = default;
  /*! True when a frame is taken at control step k (period dt). */
  virtual bool frameDue(unsigned int k, double dt) const = 0;
  /*! Measures the features at pose cMo (scenario point order); false when the target is not found. */
  virtual bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) = 0;
  /*! Nominal time between frames (s); 0 for a sensor read at every control step. */
  virtual double period() const = 0;
  /*! "geometric" or "image". */
  virtual std::string mode() const = 0;
};

/*! Exact projection at every control step (geometric mode). */
class GeometricSensor : public FeatureSensor
{
public:
  explicit GeometricSensor(const Scenario &scenario) : m_scenario(scenario) {}
  bool frameDue(unsigned int, double) const override { return true; }
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  double period() const override { return 0; }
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

  A frame is taken at the first control step at or after each multiple of 1 / rate, so a 60 Hz
  camera on a 1 ms loop alternates 16 and 17 ms between frames. Frames are dropped at random with
  probability dropRate (seeded by faults.seed). The last frame and its corners are kept for display.
*/
class ImageSensor : public FeatureSensor
{
public:
  /*! Throws std::invalid_argument unless the scenario's points are the corners (-h,-h), (h,-h),
      (h,h), (-h,h) of a square in z = 0: the tag's black square, h half its width. */
  ImageSensor(const ImageSettings &settings, const Scenario &scenario);
  bool frameDue(unsigned int k, double dt) const override;
  bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) override;
  double period() const override { return 1 / m_settings.rate; }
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
