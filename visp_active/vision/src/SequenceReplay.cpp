#include <visp_active/internal/Checks.h>
#include <visp_active/internal/ExclusiveUse.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/vision/SequenceReplay.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <visp3/core/vpException.h>
#include <visp3/io/vpImageIo.h>

namespace visp_active
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A stamp within this of a period's time, relative to max(1 s, t), is at that period: the
// tolerance with which CaseSimulation delivers a late frame and ActiveServo takes a stamp.
double tolerance(double t) { return 1e-9 * std::max(1.0, std::abs(t)); }

const Sequence &validated(const Sequence &sequence)
{
  sequence.validate();
  return sequence;
}

void append(std::vector<double> &dst, const vpColVector &v, unsigned int size)
{
  if (v.size() == size)
    dst.insert(dst.end(), v.data, v.data + size);
  else
    dst.insert(dst.end(), size, kNaN);
}

std::string row(unsigned int k) { return std::to_string(k + 1); }
} // namespace

SequenceReplay::SequenceReplay(const Sequence &sequence, ControlLaw law, DepthSource depth,
                               const DetectorSettings &detector, bool searchWindow)
  : SequenceReplay(sequence, sequence.servo.value_or(ServoSettings()), law, depth, detector, searchWindow)
{
}

SequenceReplay::SequenceReplay(const Sequence &sequence, const ServoSettings &settings, ControlLaw law,
                               DepthSource depth, const DetectorSettings &detector, bool searchWindow)
  : m_sequence(validated(sequence)),
    m_needsTruth(depth == DepthSource::External || settings.activation == ActivationCriterion::Mode::Oracle),
    m_servo(sequence.desiredFeatures, sequence.desiredDepths, law, depth, sequence.ofRecording(settings)),
    m_chi(sequence.pointCount(), kNaN), m_u(6)
{
  if (m_needsTruth && (sequence.poseCount() == 0 || sequence.poseStamp[0] > sequence.periodStamp[0] +
                                                                              tolerance(sequence.periodStamp[0])))
    throw std::invalid_argument(std::string(depth == DepthSource::External ? "the true depths (DepthSource::External)"
                                                                           : "active.activation = \"oracle\"") +
                                ": the truth is read from poses.csv, from the first control period on, and the "
                                "recording has no pose there");
  if (sequence.imageFrames()) {
    if (!(squareSide(sequence.points) > 0))
      throw std::invalid_argument("sequence.toml target.points: image frames are searched for the AprilTag, so the "
                                  "points must be the corners (-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0) of its black "
                                  "square");
    m_tracker = std::make_unique<TagTracker>(vpCameraParameters(sequence.px, sequence.py, sequence.u0, sequence.v0),
                                             detector, searchWindow);
  }
  m_servo.setMeasurementPeriod(sequence.rate > 0 ? 1 / sequence.rate : 0);
  const size_t K = sequence.periodCount(), n = sequence.pointCount();
  m_log.pointCount = sequence.pointCount();
  for (auto *v : {&m_log.t, &m_log.period, &m_log.indicator, &m_log.sigmaSquared, &m_log.nu})
    v->reserve(K);
  for (auto *v : {&m_log.frame, &m_log.phase, &m_log.active})
    v->reserve(K);
  m_log.chiHat.reserve(n * K);
  m_log.chi.reserve(n * K);
  m_log.features.reserve(2 * n * K);
  m_log.command.reserve(6 * K);
  m_log.twist.reserve(6 * K);
  m_log.status = servoStatusName(m_servo.status());
}

void SequenceReplay::expose(unsigned int k)
{
  // what CaseSimulation does at a frame's exposure: nothing once the target is lost; the
  // prediction for the detector's window first, then the measurement, on its way if found
  if (m_servo.targetLost()) {
    ++m_log.framesSkipped;
    return;
  }
  if (!m_tracker) {
    m_sequence.frameFeatures(k, m_s);
    m_pending.emplace_back(k, m_s);
    return;
  }
  if (m_servo.measured())
    m_tracker->predict(m_servo.predictedFeatures());
  const std::string &name = m_sequence.frameImage[k];
  try {
    m_sequence.readFrameImage(k, [this](const std::string &opened, bool png) {
      if (png)
        vpImageIo::readPNG(m_image, opened);
      else
        vpImageIo::readPGM(m_image, opened);
    });
  } catch (const vpException &e) { // ViSP's message does not name the file
    throw std::invalid_argument("frames.csv row " + row(k) + ": image '" + name + "' cannot be read: " +
                                e.getStringMessage());
  } catch (const std::invalid_argument &e) { // "image 'NAME': ..."
    throw std::invalid_argument("frames.csv row " + row(k) + ": " + e.what());
  }
  if (m_image.getWidth() != m_sequence.width || m_image.getHeight() != m_sequence.height)
    throw std::invalid_argument("frames.csv row " + row(k) + ": image '" + name + "' reads as " +
                                std::to_string(m_image.getWidth()) + "x" + std::to_string(m_image.getHeight()) +
                                " pixels, the camera's are " + std::to_string(m_sequence.width) + "x" +
                                std::to_string(m_sequence.height));
  if (m_tracker->track(m_image, m_s))
    m_pending.emplace_back(k, m_s);
  else
    ++m_log.framesMissed;
}

void SequenceReplay::trueDepths(double stamp)
{
  const Sequence &q = m_sequence;
  while (m_nextPose < q.poseCount() && q.poseStamp[m_nextPose] <= stamp + tolerance(stamp))
    ++m_nextPose;
  m_chi = kNaN;
  if (m_nextPose == 0)
    return;
  const vpHomogeneousMatrix cMo = q.poseAt(m_nextPose - 1);
  for (unsigned int i = 0; i < q.pointCount(); ++i) {
    const double Z = cMo[2][0] * q.points[i][0] + cMo[2][1] * q.points[i][1] + cMo[2][2] * q.points[i][2] + cMo[2][3];
    if (Z > 0)
      m_chi[i] = 1 / Z;
    else if (m_needsTruth)
      throw std::invalid_argument("poses.csv row " + row(m_nextPose - 1) + ": point " + std::to_string(i) +
                                  " is behind the camera: no true depth for the servo");
  }
}

bool SequenceReplay::step()
{
  const Sequence &q = m_sequence;
  if (m_k >= q.periodCount())
    return false;
  const double t0 = q.periodStamp[0], stamp = q.periodStamp[m_k], t = stamp - t0;
  while (m_nextFrame < q.frameCount() && q.frameStamp[m_nextFrame] - t0 <= t + tolerance(t))
    expose(m_nextFrame++);
  // the oldest frame on its way whose arrival has passed, one a period (CaseSimulation::deliver)
  const bool fresh = !m_pending.empty() && q.frameArrival[m_pending.front().first] - t0 <= t + tolerance(t);
  trueDepths(stamp);
  if (q.poseCount() > 0 && m_nextPose > 0 && std::all_of(m_chi.data, m_chi.data + m_chi.size(),
                                                         [](double c) { return std::isfinite(c); }))
    m_servo.setTrueDepths(m_chi);
  if (!q.limits.empty()) // the robot's limits the servo was given at this period
    m_servo.setMotionLimits(q.limits[m_k]);
  for (unsigned int j = 0; j < 6; ++j)
    m_u[j] = q.twist[m_k][j];
  if (fresh) {
    const auto &[k, s] = m_pending.front();
    try {
      m_servo.update(s, q.frameStamp[k] - t0, m_u, q.period[m_k]);
    } catch (const std::invalid_argument &err) {
      throw std::invalid_argument("frames.csv row " + row(k) + ", delivered at twists.csv row " + row(m_k) + ": " +
                                  err.what());
    }
    m_pending.pop_front();
    ++m_log.framesDelivered;
  } else {
    m_servo.update(m_u, q.period[m_k]);
  }
  record(fresh);
  ++m_k;
  if (m_k == q.periodCount())
    m_log.framesPending = static_cast<unsigned int>(m_pending.size()) + (q.frameCount() - m_nextFrame);
  return m_k < q.periodCount();
}

void SequenceReplay::record(bool fresh)
{
  const Sequence &q = m_sequence;
  const unsigned int n = q.pointCount();
  m_log.t.push_back(q.periodStamp[m_k] - q.periodStamp[0]);
  m_log.period.push_back(q.period[m_k]);
  m_log.frame.push_back(fresh ? 1 : 0);
  m_log.phase.push_back(static_cast<int>(m_servo.phase()));
  m_log.active.push_back(m_servo.active() ? 1 : 0);
  m_log.indicator.push_back(m_servo.activationIndicator());
  m_log.sigmaSquared.push_back(m_servo.sigmaSquared());
  m_log.nu.push_back(m_servo.nu());
  append(m_log.chiHat, m_servo.chiHat(), n);
  append(m_log.chi, m_chi, n);
  append(m_log.features, m_servo.features(), 2 * n);
  append(m_log.command, m_servo.command(), 6);
  append(m_log.twist, m_u, 6);
  m_log.status = servoStatusName(m_servo.status());
  m_log.message = m_servo.message();
}

const ReplayLog &SequenceReplay::run()
{
  runSteps(m_sequence.periodCount());
  return m_log;
}

unsigned int SequenceReplay::runSteps(unsigned int n)
{
  const ExclusiveUse use({this, &m_log, &m_servo, m_servo.observer(), &m_servo.switching(), &m_servo.criterion(),
                          &m_servo.projection(), &m_servo.orbit(),
                          m_tracker.get()},
                         "this SequenceReplay");
  unsigned int done = 0;
  while (done < n && m_k < m_sequence.periodCount()) {
    step();
    ++done;
  }
  return done;
}
} // namespace visp_active
