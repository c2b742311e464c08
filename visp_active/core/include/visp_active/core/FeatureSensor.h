/*!
  \file FeatureSensor.h
  \brief The sensor interface of the loop: where the point features come from, and when.
*/
#pragma once

#include <string>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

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
  /*! The same for a loop whose periods vary: a frame is due at the step at time t, the previous
      one having been at tPrevious, when a multiple of 1 / rate lies in (tPrevious, t]. */
  bool frameDueAt(double tPrevious, double t) const;
  /*! Measures the features at pose cMo (scenario point order); false when the target is not found. */
  virtual bool measure(const vpHomogeneousMatrix &cMo, vpColVector &s) = 0;
  /*! Where the controller expects the features at the next measurement (2N, normalized): its
      prediction from the last measurement and the twist. A camera may search there first; the
      default ignores it. */
  virtual void predict(const vpColVector &s) { (void)s; }
  /*! Writes the image of the last frame to \p path (its extension gives the format), for a
      recording (SequenceRecorder::Frames::Images); false when the sensor has none (the default:
      a sensor of features, or a frame that was lost). */
  virtual bool writeFrame(const std::string &path) const
  {
    (void)path;
    return false;
  }
  /*! The floor this sensor sets on nu near the goal: the RMS norm of the error of its features
      against the exact projection, over views around the desired pose \p cdMo (normalized
      units; a converged servo's nu settles at about this level). NaN when the sensor cannot tell
      (the default); 0 for exact features. */
  virtual double errorFloor(const vpHomogeneousMatrix &cdMo) const;
  /*! Nominal time between frames (s); 0 for a sensor read at every control step. */
  double period() const { return m_rate > 0 ? 1 / m_rate : 0; }
  /*! Frames per second; 0 for a sensor read at every control step. */
  double rate() const { return m_rate; }
  /*! "geometric" or "image". */
  virtual std::string mode() const = 0;

private:
  double m_rate;
};

} // namespace visp_active
