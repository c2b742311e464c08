#include <visp_active/core/ActiveServo.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/core/InteractionMatrix.h>
#include <visp_active/core/SfmModel.h>

#include "PointKernels.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
namespace
{
const ServoSettings &validated(const ServoSettings &settings)
{
  settings.validate();
  return settings;
}

vpColVector stackFeatures(const std::vector<vpFeaturePoint> &points)
{
  vpColVector s(2 * static_cast<unsigned int>(points.size()));
  for (unsigned int i = 0; i < points.size(); ++i) {
    s[2 * i] = points[i].get_x();
    s[2 * i + 1] = points[i].get_y();
  }
  return s;
}

vpColVector inverseDepths(const std::vector<vpFeaturePoint> &points)
{
  vpColVector chi(static_cast<unsigned int>(points.size()));
  for (unsigned int i = 0; i < points.size(); ++i)
    chi[i] = 1 / points[i].get_Z();
  return chi;
}

// The ascent is stuck when ActiveCost::ascentRatio falls below this: it is about 2 for a lateral
// motion, 0.6 to 0.9 at its lowest over the poses users try, 0.03 at a pure rotation about the
// optical axis.
constexpr double kStuckRatio = 0.3;
// Rate (1/s) at which the seed brings the speed along its direction up to ServoSettings::seed.
constexpr double kSeedRate = 40;
// A stamp within this of now, relative to max(1 s, now), is now: the caller's clock and the servo's
// sums of the periods may round differently. Times are relative to the servo's origin, so this does
// not grow with a caller's clock (ActiveServo::updateAt adds the resolution of its readings).
constexpr double kStampTolerance = 1e-9;
// The directions of L that law (3) leaves to the optimisation below nu_switch: the two orbits about
// the target, L's weakest by a factor 15 at the default desired pose (SecondOrderIbvs).
constexpr unsigned int kFreedDirections = 2;
// Rate (1/s) at which the bounded excitation brings the null-space twist to its orbit: the orbit's
// speed within 0.3 s, a few of the observer's time constants at the orbit's excitation.
constexpr double kOrbitRate = 10;
// Weights of the orbit's lateral acceleration and of the damping of the null-space twist against
// the alignment's |L n - t|^2 (AlignmentTask::Secondary): the orbit moves the features at L's
// weakest singular values (0.01 to 0.1), so a weight of 1 gives it the lateral directions; the
// damping only settles what neither moves.
constexpr double kLateralWeight = 1, kDampingWeight = 1e-2;
// The projection's weights (TwistProjection::setWeights): where the bounds bind, the lateral
// translation, the excitation of every point, is given up last, the rotation and v_z that keep the
// features still first (the features then move within their image bounds, which are bounds too).
constexpr double kProjectionWeights[6] = {100, 100, 1, 1, 1, 1};
// The most memory the history of late measurements may take.
constexpr double kMaxHistoryBytes = 1e9;

} // namespace

std::string servoStatusName(ServoStatus status)
{
  switch (status) {
  case ServoStatus::Ok:
    return "ok";
  case ServoStatus::Braking:
    return "braking";
  case ServoStatus::TargetLost:
    return "target_lost";
  case ServoStatus::Diverged:
    return "diverged";
  }
  return "";
}

ActiveServo::ActiveServo(const vpColVector &sStar, const vpColVector &chiStar, ControlLaw law, DepthSource depth,
                         const ServoSettings &settings)
  : m_settings(validated(settings)), m_law(law), m_depth(depth), m_ibvs(settings.kp, settings.kv),
    m_norm(settings.kp, settings.kv), m_align(settings.kAlign),
    m_cost(settings.k, settings.kSigma, settings.gamma, settings.kD, settings.kE),
    m_criterion(settings.activation, settings.thresholdOn, settings.thresholdOff, settings.alpha),
    m_phases(settings), m_orbit(settings.turnRate), m_sStar(sStar), m_chiStar(chiStar),
    m_uDot(6, 0.0), m_command(6, 0.0), m_lastCorrection(-settings.dt),
    m_lostTime(std::numeric_limits<double>::quiet_NaN())
{
  const unsigned int n = SfmModel::pointCount(sStar);
  if (n < 3)
    throw std::invalid_argument("ActiveServo: at least 3 points are needed to constrain the 6 DOF, got " +
                                std::to_string(n));
  requireFinite(sStar.data, sStar.size(), "ActiveServo: the desired features s*");
  if (depth == DepthSource::Constant) {
    if (chiStar.size() != n)
      throw std::invalid_argument("ActiveServo: DepthSource::Constant needs chi* for each of the " +
                                  std::to_string(n) + " points, got " + std::to_string(chiStar.size()));
    for (unsigned int i = 0; i < n; ++i)
      if (!(chiStar[i] > 0) || !std::isfinite(chiStar[i]))
        throw std::invalid_argument("ActiveServo: chi*[" + std::to_string(i) + "] is not a positive inverse depth");
  }
  if (law == ControlLaw::Active && depth != DepthSource::Observer)
    throw std::invalid_argument("ActiveServo: ControlLaw::Active needs DepthSource::Observer: its active term "
                                "maximises the observer's convergence rate");
  // the history of the last max_latency seconds: periods as short as dt / 2 (a jittering loop), and
  // the one before the oldest stamp
  const double slots = settings.maxLatency > 0 ? std::ceil(2 * settings.maxLatency / settings.dt) + 2 : 0;
  const double stride = 7 + (depth == DepthSource::Observer ? 12.0 * n : 0.0);
  if (slots * stride * sizeof(double) > kMaxHistoryBytes)
    throw std::invalid_argument("tracking.max_latency = " + formatNumber(settings.maxLatency) +
                                " s: keeping that much history at simulation.dt = " + formatNumber(settings.dt) +
                                " s needs " + formatNumber(slots * stride * sizeof(double) / 1e9) +
                                " GB; lower it or lengthen the period");
  if (depth == DepthSource::Observer)
    m_observer = std::make_unique<Observer>(settings.alpha, settings.d); // initialised at the first measurement
  m_chiLaw.resize(n, false);
  m_chiLaw = depth == DepthSource::Constant ? chiStar : vpColVector(n, settings.chiHat0);
  // the law's storage, sized once: update() allocates nothing but at the first measurement and while seeding
  m_L.resize(2 * n, 6);
  m_Ldot.resize(2 * n, 6);
  m_P.resize(6, 6);
  m_chiDot.resize(n);
  m_innovationRate.resize(n); // zeros
  m_frameInnovationRate.resize(n);
  m_uHistory.resize(6);
  m_xiFrame.resize(2 * n);
  m_r.resize(6);
  m_alignAcc.resize(6);
  m_secondary.damped.resize(6);
  m_mainAcc.resize(6);
  m_mainTwist.resize(6);
  m_feasible.resize(6);
  m_historySlots = static_cast<unsigned int>(slots);
  m_historyStride = static_cast<unsigned int>(stride);
  m_history.assign(static_cast<size_t>(slots * stride), 0.0);
  m_projection.setWeights(kProjectionWeights);
}

ActiveServo::ActiveServo(const std::vector<vpFeaturePoint> &desired, ControlLaw law, DepthSource depth,
                         const ServoSettings &settings)
  : ActiveServo(stackFeatures(desired), inverseDepths(desired), law, depth, settings)
{
}

void ActiveServo::setMeasurementPeriod(double period)
{
  if (!(period >= 0) || !std::isfinite(period))
    throw std::invalid_argument("ActiveServo::setMeasurementPeriod: the period must be >= 0 s, got " +
                                formatNumber(period));
  m_measurementPeriod = period;
}

void ActiveServo::setTrueDepths(const vpColVector &chi)
{
  if (chi.size() != m_sStar.size() / 2)
    throw std::invalid_argument("ActiveServo::setTrueDepths: expected " + std::to_string(m_sStar.size() / 2) +
                                " inverse depths, got " + std::to_string(chi.size()));
  for (unsigned int i = 0; i < chi.size(); ++i)
    if (!(chi[i] > 0) || !std::isfinite(chi[i]))
      throw std::invalid_argument("ActiveServo::setTrueDepths: chi[" + std::to_string(i) + "] = " +
                                  formatNumber(chi[i]) + " is not a positive inverse depth");
  m_chiTrue = chi;
}

void ActiveServo::setMotionLimits(const MotionLimits &limits)
{
  limits.validate();
  m_limits = limits;
}

ServoStatus ActiveServo::status() const
{
  if (m_diverged)
    return ServoStatus::Diverged;
  if (m_lost)
    return ServoStatus::TargetLost;
  return m_measuredOnce ? ServoStatus::Ok : ServoStatus::Braking;
}

double ActiveServo::nu() const
{
  return m_e.size() ? m_e.frobeniusNorm() : std::numeric_limits<double>::quiet_NaN();
}

const vpColVector &ActiveServo::update(const vpColVector &s, double stamp, const vpColVector &u, double period)
{
  checkMeasurement(s, stamp);
  requireOwnClock();
  return this->period(&s, stamp, u, period);
}

const vpColVector &ActiveServo::update(const std::vector<vpFeaturePoint> &s, double stamp, const vpColVector &u,
                                       double period)
{
  return update(stackFeatures(s), stamp, u, period);
}

const vpColVector &ActiveServo::update(const vpColVector &u, double period)
{
  requireOwnClock();
  return this->period(nullptr, 0, u, period);
}

void ActiveServo::requireOwnClock() const
{
  if (m_callersClock)
    throw std::invalid_argument("ActiveServo::update: the servo runs on the caller's clock (its first period was "
                                "updateAt()); pass each period's now to updateAt()");
}

const vpColVector &ActiveServo::updateAt(double now, const vpColVector &s, double stamp, const vpColVector &u)
{
  checkMeasurement(s, stamp);
  return callersPeriod(now, &s, stamp, u);
}

const vpColVector &ActiveServo::updateAt(double now, const std::vector<vpFeaturePoint> &s, double stamp,
                                         const vpColVector &u)
{
  return updateAt(now, stackFeatures(s), stamp, u);
}

const vpColVector &ActiveServo::updateAt(double now, const vpColVector &u) { return callersPeriod(now, nullptr, 0, u); }

void ActiveServo::checkMeasurement(const vpColVector &s, double stamp) const
{
  if (s.size() != m_sStar.size())
    throw std::invalid_argument("ActiveServo::update: the features have " + std::to_string(s.size()) +
                                " entries, s* has " + std::to_string(m_sStar.size()));
  requireFinite(s.data, s.size(), "ActiveServo: the measured features s");
  if (!std::isfinite(stamp))
    throw std::invalid_argument("ActiveServo::update: the time stamp is not finite");
}

const vpColVector &ActiveServo::callersPeriod(double now, const vpColVector *s, double stamp, const vpColVector &u)
{
  if (!std::isfinite(now))
    throw std::invalid_argument("ActiveServo::updateAt: now is not finite");
  if (m_k > 0 && !m_callersClock)
    throw std::invalid_argument("ActiveServo::updateAt: the servo runs on its own clock (its first period was "
                                "update() with a period); use updateAt() from the first period on");
  // The origin is the first accepted period's now; every time inside is relative to it.
  const double origin = m_k == 0 ? now : m_origin;
  // Two readings of the caller's clock each round to half its ulp there: a difference within this
  // is the same time (a period of dt, a frame exposed now).
  const double magnitude = std::max(std::abs(now), std::abs(origin));
  const double resolution = 2 * (std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude);
  double h = 0;
  if (m_k > 0) {
    h = (now - origin) - m_time;
    if (!(now > m_callersNow) || !(h > 0))
      throw std::invalid_argument("ActiveServo::updateAt: now = " + formatTime(now) +
                                  " s is not after the previous period's " + formatTime(m_callersNow) + " s");
    if (std::abs(h - m_settings.dt) <= resolution)
      h = m_settings.dt;
  }
  const double savedOrigin = m_origin, savedResolution = m_clockResolution;
  m_origin = origin;
  m_clockResolution = resolution;
  try {
    const vpColVector &command = period(s, stamp - origin, u, h);
    m_callersClock = true;
    m_callersNow = now;
    return command;
  } catch (...) { // refused: the servo as it was, the next call's now may be its first again
    m_origin = savedOrigin;
    m_clockResolution = savedResolution;
    throw;
  }
}

double ActiveServo::stampTolerance(double now) const
{
  return kStampTolerance * std::max(1.0, std::abs(now)) + m_clockResolution;
}

std::string ActiveServo::formatTime(double t)
{
  if (std::abs(t) < 1e5)
    return formatNumber(t);
  std::ostringstream out; // a caller's epoch time, to the microsecond
  out << std::fixed << std::setprecision(6) << t;
  return out.str();
}

void ActiveServo::checkStamp(double stamp, double now) const
{
  const double tolerance = stampTolerance(now);
  // (the message is made only when refusing: a period allocates nothing)
  auto stamped = [&] { return "ActiveServo::update: the measurement is stamped " + formatTime(m_origin + stamp) + " s"; };
  if (stamp > now + tolerance)
    throw std::invalid_argument(stamped() + ", later than now (" + formatTime(m_origin + now) + " s)");
  if (m_measuredOnce && stamp <= m_lastMeasurement)
    throw std::invalid_argument(stamped() + ", not after the previous one's " +
                                formatTime(m_origin + m_lastMeasurement) + " s");
  if (stamp >= now - tolerance)
    return;
  // at the first period nothing is known of the motion before it: a late frame is taken as now
  const double oldest = m_historyCount ? m_history[((m_historyHead + m_historySlots - m_historyCount) % m_historySlots) *
                                                   m_historyStride]
                                       : -std::numeric_limits<double>::infinity(); // max_latency bounds it
  if (stamp < oldest || now - stamp > m_settings.maxLatency + tolerance)
    throw std::invalid_argument(stamped() + ", " + formatNumber(now - stamp) + " s before now (" +
                                formatTime(m_origin + now) + " s): later than tracking.max_latency = " +
                                formatNumber(m_settings.maxLatency) + " s allows");
}

const vpColVector &ActiveServo::period(const vpColVector *s, double stamp, const vpColVector &u, double h)
{
  // everything is checked before anything changes: a refused call leaves the servo as it was
  if (u.size() != 6)
    throw std::invalid_argument("ActiveServo::update: the executed twist u must have 6 entries, got " +
                                std::to_string(u.size()));
  requireFinite(u.data, u.size(), "ActiveServo: the executed twist u");
  if (h == 0)
    h = m_settings.dt;
  if (!(h > 0) || !std::isfinite(h))
    throw std::invalid_argument("ActiveServo::update: the period must be a positive time (s), got " + formatNumber(h));
  // time = k dt + the sum of the periods' departures from dt: exactly k dt while every period is nominal
  const double offset = m_k == 0 ? 0.0 : m_timeOffset + (h - m_settings.dt);
  const double now = m_k * m_settings.dt + offset;
  if (s)
    checkStamp(stamp, now);
  if (m_depth == DepthSource::External && m_chiTrue.size() == 0) // External has no observer: the law reads them
    throw std::logic_error("ActiveServo: DepthSource::External needs setTrueDepths() before update()");

  if (m_k > 0)
    advance(h);
  m_timeOffset = offset;
  m_time = now;
  const bool stopped = m_lost || m_diverged;
  const bool fresh = s != nullptr && !stopped;
  if (fresh)
    takeMeasurement(*s, stamp, u);
  else if (m_observer && m_measuredOnce && !m_diverged)
    m_observer->predict(u); // the model runs on, braking or not
  if (m_observer && m_measuredOnce)
    m_chiLaw = m_observer->chiHat();
  else if (m_depth == DepthSource::External)
    m_chiLaw = m_chiTrue;
  remember(u);
  // the lost-target timeout counts from the last measurement; before the first, only startup_timeout
  const bool timedOut = m_measuredOnce ? m_time - m_lastMeasurement > m_settings.lostTimeout
                                       : m_settings.startupTimeout > 0 && m_time > m_settings.startupTimeout;
  if (!stopped && timedOut) {
    m_lost = true;
    m_lostTime = m_time;
    m_message = m_measuredOnce ? "no measurement since t = " + formatTime(lastMeasurementTime()) + " s"
                               : std::string("the target was never detected");
  }

  m_wasActive = m_active;
  m_active = false;
  m_nullSpace = NullSpace::None;
  m_projecting = false;
  if (!braking()) {
    m_e.resize(m_s.size(), false);
    for (unsigned int r = 0; r < m_s.size(); ++r)
      m_e[r] = m_s[r] - m_sStar[r];
    try {
      lawAcceleration(u, fresh);
    } catch (const std::domain_error &err) { // a law singular, an estimate unusable
      diverge(err.what());
    }
  }
  if (braking())
    for (unsigned int k = 0; k < 6; ++k)
      m_uDot[k] = u[k] * -m_settings.brakeRate;
  const double dt = m_settings.dt;
  for (unsigned int k = 0; k < 6; ++k)
    m_command[k] = u[k] + dt * m_uDot[k];
  if (!braking() && checkDivergence())
    for (unsigned int k = 0; k < 6; ++k) {
      m_uDot[k] = u[k] * -m_settings.brakeRate;
      m_command[k] = u[k] + dt * m_uDot[k];
    }
  bound(u);
  if (m_measuredOnce && !braking()) {
    m_sPredicted.resize(m_s.size(), false);
    for (unsigned int r = 0; r < m_s.size(); ++r)
      m_sPredicted[r] = m_s[r] + m_eDot[r] * dt;
  }
  ++m_k;
  return m_command;
}

void ActiveServo::advance(double h)
{
  // the observer integrates the derivatives of the previous period over the time that elapsed,
  // and the features the law uses are predicted over it
  if (m_observer && m_measuredOnce)
    m_observer->integrate(h);
  if (m_measuredOnce && !braking())
    for (unsigned int r = 0; r < m_s.size(); ++r)
      m_s[r] += m_eDot[r] * h;
}

void ActiveServo::takeMeasurement(const vpColVector &s, double stamp, const vpColVector &u)
{
  const bool late = m_historyCount > 0 && stamp < m_time - stampTolerance(m_time);
  if (!late) // exposed now, whichever way the caller's clock and the periods' sum rounded; or the first period's
    stamp = m_time;
  m_sMeasured = s;
  if (late) {
    stamp = replayFrom(s, stamp); // the observer corrected (or started) at the stamp, carried to now
    if (m_observer)
      m_observer->predict(u);
  } else {
    m_s = s;
    if (m_observer && !m_measuredOnce) {
      m_observer->initialize(m_s, vpColVector(m_s.size() / 2, m_settings.chiHat0)); // s_hat(0) = s(0)
      m_observer->computeDerivatives(m_s, u);                                         // xi = 0: the model
    } else if (m_observer) {
      correctObserver(s, u, stamp);
    }
  }
  m_measuredOnce = true;
  m_lastMeasurement = stamp;
  if (m_observer) { // the innovation of this measurement for the criterion and L', wherever it was applied
    for (unsigned int i = 0; i < m_chiLaw.size(); ++i)
      m_innovationRate[i] = m_frameInnovationRate[i];
  }
  m_lastCorrection = stamp;
}

void ActiveServo::correctObserver(const vpColVector &s, const vpColVector &u, double stamp)
{
  // A measurement at every period is eq. (2) itself; a slower one corrects the estimates for the
  // time since the previous one (Observer::correct, exact at any rate), at most a measurement
  // interval (period + dt, as measurements fall on control periods) so that the correction after
  // dropped frames stays what the camera's rate makes it.
  if (m_measurementPeriod == 0 && stamp >= m_time - stampTolerance(m_time))
    m_observer->computeDerivatives(s, u);
  else
    m_observer->correct(s, u, std::min(stamp - m_lastCorrection, m_measurementPeriod + m_settings.dt));
  m_xiFrame = m_observer->xi();
  for (unsigned int i = 0; i < m_chiLaw.size(); ++i)
    m_frameInnovationRate[i] = m_observer->chiHatDot()[i] - m_observer->chiHatModelDot()[i];
}
void ActiveServo::lawAcceleration(const vpColVector &u, bool fresh)
{
  bool wantActive = false;
  if (m_law == ControlLaw::Active) {
    const vpColVector &xi = fresh ? m_xiFrame : m_observer->xi(); // a late frame's, applied at its stamp
    wantActive = m_criterion.update(m_observer->predictedError(), xi, m_chiLaw, m_chiTrue);
    if (m_criterion.restarted()) {
      // The estimate is poor again, a target that moved: the innovation carries the features' jump
      // rather than depth information, so the observer restarts from the measurement, keeping
      // chi_hat, and its predicted error from 1.
      for (unsigned int i = 0; i < m_chiLaw.size(); ++i)
        if (!(m_chiLaw[i] > 0))
          throw std::domain_error("the inverse-depth estimate of point " + std::to_string(i) + " is " +
                                  formatNumber(m_chiLaw[i]) + " 1/m, outside (0, " +
                                  formatNumber(m_settings.maxInverseDepth) + "] (limits.max_inverse_depth)");
      m_observer->initialize(m_s, m_observer->chiHat());
      m_observer->computeDerivatives(m_s, u);
      m_innovationRate = 0; // the innovation held for L' restarts too
    }
  }
  // Velocity of the chi the law uses, for L': 0 for chi*, f_u with the truth, and for the observer
  // f_u plus the innovation (in the first second it is several times f_u) at its rate, the last
  // measurement's held until the next: a slower camera's correction spread over its interval
  // (Observer::chiHatDot), not the jump of the correction, which L' u would turn into a kick of the
  // twist at every frame.
  const unsigned int n = m_chiLaw.size();
  switch (m_depth) {
  case DepthSource::Observer:
    for (unsigned int i = 0; i < n; ++i)
      m_chiDot[i] = m_observer->chiHatModelDot()[i] + m_innovationRate[i];
    break;
  case DepthSource::Constant:
    m_chiDot.resize(n, true);
    break;
  case DepthSource::External:
    m_chiDot.resize(n, false);
    for (unsigned int i = 0; i < n; ++i)
      m_chiDot[i] = kernels::fu(m_s[2 * i], m_s[2 * i + 1], m_chiLaw[i], u.data);
    break;
  }
  InteractionMatrix::compute(m_s, m_chiLaw, m_L);
  m_eDot.resize(2 * n, false);
  for (unsigned int r = 0; r < 2 * n; ++r)
    m_eDot[r] = m_L[r][0] * u[0] + m_L[r][1] * u[1] + m_L[r][2] * u[2] + m_L[r][3] * u[3] + m_L[r][4] * u[4] +
                m_L[r][5] * u[5]; // e' = L u
  InteractionMatrix::derivative(m_s, m_chiLaw, m_eDot, m_chiDot, m_Ldot);
  if (m_law == ControlLaw::Classical)
    return m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_uDot); // eq. (3)

  m_phase = m_phases.update(m_time, m_e, m_eDot, m_L, wantActive);
  switch (m_phase) {
  case Phase::Norm:
    m_active = wantActive;
    m_norm.update(m_e, m_L, m_Ldot, u);
    m_nullSpace = NullSpace::Norm;
    if (m_settings.excitation == ExcitationMode::Bounded)
      return m_active ? boundedAcceleration(u) : dampedAlignment(u);
    return gradientAcceleration(u);
  case Phase::Align:
    m_norm.update(m_e, m_L, m_Ldot, u);
    m_nullSpace = NullSpace::Norm;
    return m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, m_uDot);
  case Phase::Classical:
    if (!wantActive)
      break;
    // the estimate is poor below nu_switch (a target that moved, a slow robot): law (3) on the
    // dominant directions of L, the optimisation in the weakest, the orbits about the target
    m_active = true;
    m_nullSpace = NullSpace::Freed;
    if (m_settings.excitation == ExcitationMode::Bounded)
      return boundedAcceleration(u);
    return gradientAcceleration(u);
  }
  m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_uDot); // eq. (3)
}

void ActiveServo::gradientAcceleration(const vpColVector &u)
{
  if (m_phase == Phase::Classical) { // the orbit at orbit_speed in the freed directions
    orbitExcitation(u, m_r);
    addLimitAvoidance(m_r);
    return m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_r, kFreedDirections, m_uDot);
  }
  m_cost.term(m_s, u, m_active, m_r);
  m_cost.addSwirlPenalty(m_e, m_eDot, m_L, m_r);
  if (m_active)
    addSeed(u, m_r);
  else
    m_seeding = false;
  addLimitAvoidance(m_r);
  m_norm.acceleration(m_r, m_uDot); // eq. (4)
  swirlLimiter(u);
}

void ActiveServo::swirlLimiter(const vpColVector &u)
{
  // e turning about s* at w = |e_perp| / nu faster than swirl_limit is taken over by the alignment
  // law, fully at twice the limit (see ServoSettings::swirlLimit).
  const double limit = m_settings.swirlLimit;
  const double w = limit > 0 ? AlignmentTask::perpendicularErrorNorm(m_e, m_eDot) / m_norm.nu() : 0;
  const double beta = limit > 0 ? std::clamp((w - limit) / limit, 0.0, 1.0) : 0;
  if (beta > 0) {
    m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, m_alignAcc);
    for (unsigned int k = 0; k < 6; ++k)
      m_uDot[k] = m_uDot[k] * (1 - beta) + m_alignAcc[k] * beta;
  }
}

void ActiveServo::dampedAlignment(const vpColVector &u)
{
  // The bounded excitation's idle norm law and alignment phase: the alignment, the null-space twist
  // damped at kOrbitRate where the alignment does not act (the orbit left over, which moves the
  // features least: the plain alignment would turn it at the rate of L's weakest directions).
  m_norm.projector(m_P);
  for (unsigned int k = 0; k < 6; ++k) {
    double null = 0;
    for (unsigned int j = 0; j < 6; ++j)
      null += m_P[k][j] * u[j];
    m_r[k] = -kOrbitRate * null;
  }
  addLimitAvoidance(m_r);
  AlignmentTask::Secondary &damping = m_secondary; // a member: its vector sized once
  damping.lateral[0] = damping.lateral[1] = damping.lateralWeight = 0;
  damping.damped = m_r;
  damping.dampingWeight = kDampingWeight;
  m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, damping, m_uDot);
}

void ActiveServo::boundedAcceleration(const vpColVector &u)
{
  // The main task's rows M, orthonormal (J_nu in the norm phase, below nu_switch the dominant
  // directions of L), and
  // P the projector on their null space; the main task's twist at the next period, x_main; the
  // bounds of this period around it; the orbit the bounds let go fastest; then the null-space twist
  // is brought to that orbit, and the command is projected within the bounds (bound()).
  const double dt = m_settings.dt;
  if (m_phase == Phase::Norm) {
    m_mainRows.resize(1, 6, false);
    const double norm = std::sqrt(m_norm.jacobian().sumSquare());
    for (unsigned int k = 0; k < 6; ++k)
      m_mainRows[0][k] = m_norm.jacobian()[k] / norm;
    m_mainAcc = m_norm.mainAcceleration();
  } else {
    SecondOrderIbvs::freedProjector(m_L, kFreedDirections, m_P, m_mainRows); // m_P rebuilt from the rows below
    m_r = 0;
    m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_r, kFreedDirections, m_mainAcc); // the dominant directions alone
  }
  m_P.eye(6);
  for (unsigned int r = 0; r < m_mainRows.getRows(); ++r)
    for (unsigned int i = 0; i < 6; ++i)
      for (unsigned int j = 0; j < 6; ++j)
        m_P[i][j] -= m_mainRows[r][i] * m_mainRows[r][j];
  mainTwist(u, m_mainAcc);
  if (!m_wasActive)
    m_orbit.reset(); // a new excitation: the direction the bounds favour now
  setBounds();
  m_orbit.update(m_L, m_mainRows, m_projection, m_mainTwist, m_settings.orbitSpeed, dt);
  const vpColVector &q = m_orbit.twist();
  const double lateral = std::hypot(q[0], q[1]);
  // the orbit asked at orbit_speed: where the bounds do not let it go so fast, the projection keeps
  // the fastest lateral speed they let (its weights), as a linear programme on that speed would
  const double along = lateral > 0 ? m_settings.orbitSpeed / lateral : 0;
  // the null-space twist brought to the orbit at kOrbitRate: its lateral part first (the orbit's
  // excitation), the rest weakly (the alignment decides what moves the features)
  for (unsigned int k = 0; k < 6; ++k) {
    double null = 0;
    for (unsigned int j = 0; j < 6; ++j)
      null += m_P[k][j] * u[j];
    m_r[k] = kOrbitRate * (along * q[k] - (m_phase == Phase::Norm ? null : u[k]));
  }
  addLimitAvoidance(m_r);
  if (m_phase == Phase::Norm) {
    AlignmentTask::Secondary &orbit = m_secondary; // a member: its vector sized once
    orbit.lateral[0] = m_r[0];
    orbit.lateral[1] = m_r[1];
    orbit.lateralWeight = kLateralWeight;
    orbit.damped = m_r;
    orbit.dampingWeight = kDampingWeight;
    m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, orbit, m_uDot); // eq. (4), e' held along e
  } else {
    m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_r, kFreedDirections, m_uDot);
  }
  mainTwist(u, m_uDot); // the main part of the command itself: the projection's feasible point
  setBounds();
  m_projecting = true;
}

void ActiveServo::mainTwist(const vpColVector &u, const vpColVector &acceleration)
{
  for (unsigned int k = 0; k < 6; ++k) {
    double null = 0;
    for (unsigned int j = 0; j < 6; ++j)
      null += m_P[k][j] * (u[j] + m_settings.dt * acceleration[j]);
    m_mainTwist[k] = u[k] + m_settings.dt * acceleration[k] - null;
  }
}

void ActiveServo::setBounds()
{
  // The rows of C x <= c for the twist x of the next period: the robot's rates, its margins, which
  // fall at most limit_rate times themselves, and the features' distances to the image's borders
  // (fov_margin inside them) likewise. A feature the main task alone takes closer than that keeps
  // the rate the main task gives it: the main task comes first.
  m_projection.clearBounds();
  const MotionLimits &lim = m_limits;
  double row[6];
  for (unsigned int j = 0; j < lim.rateBound.size(); ++j) {
    for (unsigned int k = 0; k < 6; ++k)
      row[k] = lim.rates[j][k];
    m_projection.addBound(row, lim.rateBound[j]);
    for (unsigned int k = 0; k < 6; ++k)
      row[k] = -row[k];
    m_projection.addBound(row, lim.rateBound[j]);
  }
  for (unsigned int j = 0; j < lim.margins.size(); ++j) {
    for (unsigned int k = 0; k < 6; ++k)
      row[k] = -lim.marginRates[j][k];
    m_projection.addBound(row, m_settings.limitRate * std::max(0.0, lim.margins[j]));
  }
  const CameraSettings &cam = m_settings.camera;
  const double margin = m_settings.fovMargin;
  const double lo[2] = {(margin - cam.u0) / cam.px, (margin - cam.v0) / cam.py};
  const double hi[2] = {(cam.width - margin - cam.u0) / cam.px, (cam.height - margin - cam.v0) / cam.py};
  for (unsigned int r = 0; r < m_s.size(); ++r) {
    const double *L = m_L[r];
    const double mainRate = L[0] * m_mainTwist[0] + L[1] * m_mainTwist[1] + L[2] * m_mainTwist[2] +
                            L[3] * m_mainTwist[3] + L[4] * m_mainTwist[4] + L[5] * m_mainTwist[5];
    const unsigned int axis = r % 2;
    m_projection.addBound(L, std::max(m_settings.limitRate * std::max(0.0, hi[axis] - m_s[r]), mainRate));
    for (unsigned int k = 0; k < 6; ++k)
      row[k] = -L[k];
    m_projection.addBound(row, std::max(m_settings.limitRate * std::max(0.0, m_s[r] - lo[axis]), -mainRate));
  }
}

void ActiveServo::addSeed(const vpColVector &u, vpColVector &r)
{
  if (m_settings.seed == 0)
    return;
  m_norm.projector(m_P);
  if (!m_seeding && m_cost.ascentRatio(m_s, u, m_P) < kStuckRatio)
    m_seeding = true;
  if (!m_seeding)
    return;
  const vpColVector d = m_cost.seedDirection(m_s, u, m_P); // an eigen-decomposition: only while seeding
  const double along = d * u;
  if (along >= m_settings.seed) {
    m_seeding = false; // the ascent has started: it carries on by itself
    return;
  }
  for (unsigned int k = 0; k < 6; ++k)
    r[k] += d[k] * (m_settings.k * kSeedRate * (m_settings.seed - along));
}

void ActiveServo::orbitExcitation(const vpColVector &u, vpColVector &r)
{
  // In the freed directions (the orbits about the target) sigma^2 is largest along the direction d
  // seedDirection() picks, and grows with the speed: the optimum at a bounded speed is the orbit
  // along d at active.orbit_speed of lateral translation, the rest of the twist damped as the idle
  // null space is (r = -k k_d u). A gradient ascent cannot find it: in those directions the reward
  // of sigma^2 never outgrows the damping of the whole twist.
  SecondOrderIbvs::freedProjector(m_L, kFreedDirections, m_P);
  const vpColVector d = m_cost.seedDirection(m_s, u, m_P); // an eigen-decomposition: only in this mode
  const double lateral = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double target = lateral > 0 ? m_settings.orbitSpeed / lateral : 0, along = d * u;
  for (unsigned int k = 0; k < 6; ++k)
    r[k] = -m_settings.k * m_settings.kD * u[k] + d[k] * (m_settings.k * kSeedRate * (target - along));
}

void ActiveServo::addLimitAvoidance(vpColVector &r) const
{
  // Below its band a margin is recovered at limit_rate: the twist G^T / |G|^2 raises it at 1 /s,
  // and in the null space r = k k_d u_push makes u_push the null-space velocity the damping
  // -k k_d u settles to (ActiveCost).
  const MotionLimits &lim = m_limits;
  for (unsigned int j = 0; j < lim.margins.size(); ++j) {
    if (!(lim.margins[j] < lim.bands[j]))
      continue;
    const double *g = lim.marginRates[j];
    const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2] + g[3] * g[3] + g[4] * g[4] + g[5] * g[5];
    if (!(g2 > 0))
      continue;
    const double push = m_settings.k * m_settings.kD * m_settings.limitRate * (lim.bands[j] - lim.margins[j]) / g2;
    for (unsigned int k = 0; k < 6; ++k)
      r[k] += push * g[k];
  }
}

namespace
{
// The largest mu in [0, 1] with |a + mu b| <= bound for the 3-vectors a, b (|a| <= bound).
double normStep(const double *a, const double *b, double bound)
{
  const double bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  if (aa + 2 * ab + bb <= bound * bound)
    return 1;
  // bb mu^2 + 2 ab mu + aa - bound^2 = 0, the root >= 0 (bb > 0 here since mu = 1 fails)
  return std::clamp((-ab + std::sqrt(std::max(0.0, ab * ab - bb * (aa - bound * bound)))) / bb, 0.0, 1.0);
}

// The largest mu in [0, 1] with lo <= a + mu b <= hi, given lo <= a <= hi.
double rowStep(double a, double b, double lo, double hi)
{
  if (b > 0 && a + b > hi)
    return std::clamp((hi - a) / b, 0.0, 1.0);
  if (b < 0 && a + b < lo)
    return std::clamp((lo - a) / b, 0.0, 1.0);
  return 1;
}

// The largest s in [0, 1] with lo <= s a <= hi (lo <= 0 <= hi).
double rowScale(double a, double lo, double hi)
{
  if (a > hi)
    return hi / a;
  if (a < lo)
    return lo / a;
  return 1;
}
} // namespace

void ActiveServo::bound(const vpColVector &u)
{
  if (m_projecting) {
    // the bounded excitation: the command projected within the bounds, the main task kept; when
    // the main task alone breaks a bound or the solver fails, this period is the gradient law's
    // under the bounds below, and it is counted
    bool projected = m_projection.boundCount() == 0;
    if (!projected && feasibleStart(u))
      projected = m_projection.project(m_mainRows, m_command, m_feasible, m_command) !=
                  TwistProjection::Outcome::Failed;
    if (projected) {
      ++m_boundedPeriods;
    } else {
      ++m_fallbacks;
      m_projecting = false;
      gradientAcceleration(u);
      for (unsigned int k = 0; k < 6; ++k)
        m_command[k] = u[k] + m_settings.dt * m_uDot[k];
    }
  }
  const double vMax = m_settings.maxTranslationSpeed, wMax = m_settings.maxRotationSpeed;
  if (vMax == 0 && wMax == 0 && m_limits.empty())
    return;
  // c = main + null: the part in the null space of the main task (J_nu in the norm and alignment
  // phases, L's freed directions in the classical phase's orbit) gives way first
  double main[6], null[6] = {0, 0, 0, 0, 0, 0};
  for (unsigned int k = 0; k < 6; ++k)
    main[k] = m_command[k];
  if (m_nullSpace == NullSpace::Norm && !braking()) {
    const vpRowVector &J = m_norm.jacobian();
    const vpColVector &Jp = m_norm.jacobianPseudoInverse();
    const double along = J[0] * main[0] + J[1] * main[1] + J[2] * main[2] + J[3] * main[3] + J[4] * main[4] +
                         J[5] * main[5];
    for (unsigned int k = 0; k < 6; ++k) {
      null[k] = main[k] - Jp[k] * along;
      main[k] -= null[k];
    }
  } else if (m_nullSpace == NullSpace::Freed && !braking()) {
    for (unsigned int k = 0; k < 6; ++k)
      for (unsigned int j = 0; j < 6; ++j)
        null[k] += m_P[k][j] * m_command[j];
    for (unsigned int k = 0; k < 6; ++k)
      main[k] -= null[k];
  }
  const MotionLimits &lim = m_limits;
  auto rowDot = [](const double *row, const double *x) {
    return row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3] * x[3] + row[4] * x[4] + row[5] * x[5];
  };
  // The main part alone: scaled whole when it breaks a bound.
  double scale = 1;
  const double vm = std::sqrt(main[0] * main[0] + main[1] * main[1] + main[2] * main[2]);
  const double wm = std::sqrt(main[3] * main[3] + main[4] * main[4] + main[5] * main[5]);
  if (vMax > 0 && vm > vMax)
    scale = std::min(scale, vMax / vm);
  if (wMax > 0 && wm > wMax)
    scale = std::min(scale, wMax / wm);
  for (unsigned int j = 0; j < lim.rateBound.size(); ++j)
    scale = std::min(scale, rowScale(rowDot(lim.rates[j], main), -lim.rateBound[j], lim.rateBound[j]));
  for (unsigned int j = 0; j < lim.margins.size(); ++j) // no margin falls faster than limit_rate times it
    scale = std::min(scale, rowScale(rowDot(lim.marginRates[j], main),
                                     -m_settings.limitRate * std::max(0.0, lim.margins[j]), INFINITY));
  double mu = 0;
  if (scale == 1) { // then as much of the null-space part as the bounds leave
    mu = 1;
    if (vMax > 0)
      mu = std::min(mu, normStep(main, null, vMax));
    if (wMax > 0)
      mu = std::min(mu, normStep(main + 3, null + 3, wMax));
    for (unsigned int j = 0; j < lim.rateBound.size(); ++j)
      mu = std::min(mu, rowStep(rowDot(lim.rates[j], main), rowDot(lim.rates[j], null), -lim.rateBound[j],
                                lim.rateBound[j]));
    for (unsigned int j = 0; j < lim.margins.size(); ++j)
      mu = std::min(mu, rowStep(rowDot(lim.marginRates[j], main), rowDot(lim.marginRates[j], null),
                                -m_settings.limitRate * std::max(0.0, lim.margins[j]), INFINITY));
  }
  for (unsigned int k = 0; k < 6; ++k)
    m_command[k] = scale * (main[k] + mu * null[k]);
}

bool ActiveServo::feasibleStart(const vpColVector &u)
{
  // A twist within the bounds that keeps the main task, M x = M c: the main task's part of the
  // command alone, or else the executed twist moved along M's rows to the main task (a step of
  // dt u' at most; the twist was within the bounds of the previous period, and near a vertex the
  // main part alone may not be).
  if (m_projection.satisfied(m_mainTwist.data)) {
    m_feasible = m_mainTwist;
    return true;
  }
  m_feasible = u;
  for (unsigned int r = 0; r < m_mainRows.getRows(); ++r) {
    const double *row = m_mainRows[r];
    double gap = 0;
    for (unsigned int k = 0; k < 6; ++k)
      gap += row[k] * (m_command[k] - u[k]);
    for (unsigned int k = 0; k < 6; ++k)
      m_feasible[k] += gap * row[k];
  }
  return m_projection.satisfied(m_feasible.data);
}

void ActiveServo::diverge(const std::string &message)
{
  m_diverged = true;
  m_message = message + " at t = " + formatTime(time()) + " s";
}

bool ActiveServo::checkDivergence()
{
  for (unsigned int k = 0; k < 6; ++k)
    if (!std::isfinite(m_uDot[k])) {
      diverge("non-finite acceleration or estimate");
      return true;
    }
  for (unsigned int i = 0; i < m_chiLaw.size(); ++i)
    if (!std::isfinite(m_chiLaw[i])) {
      diverge("non-finite acceleration or estimate");
      return true;
    }
  const vpColVector &c = m_command;
  const double v = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), w = std::sqrt(c[3] * c[3] + c[4] * c[4] + c[5] * c[5]);
  std::ostringstream msg; // built only beyond a limit below: it costs more than the control step
  if (v > m_settings.divergenceSpeed) {
    msg << "the commanded speed |v| = " << v << " m/s is beyond limits.max_speed = " << m_settings.divergenceSpeed;
  } else if (w > m_settings.divergenceRotationSpeed) {
    msg << "the commanded rotation |w| = " << w << " rad/s is beyond limits.max_rotation_speed = "
        << m_settings.divergenceRotationSpeed;
  } else {
    for (unsigned int i = 0; i < m_chiLaw.size(); ++i) {
      const double x = m_chiLaw[i];
      if (!(x > 0 && x <= m_settings.maxInverseDepth)) {
        msg << "the inverse-depth estimate of point " << i << " is " << x << " 1/m, outside (0, "
            << m_settings.maxInverseDepth << "] (limits.max_inverse_depth)";
        break;
      }
    }
    if (msg.tellp() == 0)
      return false;
  }
  diverge(msg.str());
  return true;
}

void ActiveServo::remember(const vpColVector &u)
{
  if (m_historySlots == 0)
    return;
  double *slot = &m_history[static_cast<size_t>(m_historyHead) * m_historyStride];
  slot[0] = m_time;
  std::copy(u.data, u.data + 6, slot + 1);
  if (m_observer && m_measuredOnce)
    m_observer->copyState(slot + 7);
  m_historyHead = (m_historyHead + 1) % m_historySlots;
  m_historyCount = std::min(m_historyCount + 1, m_historySlots);
}

double ActiveServo::replayFrom(const vpColVector &s, double stamp)
{
  // The periods of the history, oldest first: slot(i) for i in [0, count); the last is the
  // previous period (this one is remembered after its measurement).
  auto slot = [&](unsigned int i) {
    return &m_history[static_cast<size_t>((m_historyHead + m_historySlots - m_historyCount + i) % m_historySlots) *
                      m_historyStride];
  };
  // the period the stamp falls in; a stamp within kStampTolerance of a period's time is at that
  // period, as checkStamp() has it (a caller's clock and the sums of the periods round differently:
  // one ulp earlier must not take the period before, its twist and its state)
  const double tolerance = stampTolerance(m_time);
  unsigned int j = m_historyCount - 1;
  while (j > 0 && slot(j)[0] > stamp + tolerance)
    --j;
  double *at = slot(j);
  if (stamp - at[0] <= tolerance) // at the period's time, as the loop that exposed it meant
    stamp = at[0];
  std::copy(at + 1, at + 7, m_uHistory.data);
  if (m_observer) {
    if (!m_measuredOnce) { // the first measurement starts the observer at its stamp
      m_observer->initialize(s, vpColVector(s.size() / 2, m_settings.chiHat0));
      m_observer->computeDerivatives(s, m_uHistory);
    } else { // the state at the stamp, the period's carried over the part of it before the stamp, corrected
      m_observer->setState(at + 7);
      if (stamp > at[0])
        m_observer->integrate(stamp - at[0]);
      correctObserver(s, m_uHistory, stamp);
    }
    at[0] = stamp; // the history now holds the corrected state, at the stamp
    m_observer->copyState(at + 7);
  }
  // then on to now through the twists executed since, the measured features with the estimates
  m_s = s;
  for (unsigned int i = j; i < m_historyCount; ++i) {
    const double *u = slot(i) + 1;
    if (m_observer && i > j) {
      std::copy(u, u + 6, m_uHistory.data);
      m_observer->predict(m_uHistory);
      m_observer->copyState(slot(i) + 7);
    }
    const double from = slot(i)[0], to = i + 1 < m_historyCount ? slot(i + 1)[0] : m_time;
    const double h = to - from;
    if (!(h > 0))
      continue;
    const vpColVector &chi = m_observer ? m_observer->chiHat() : m_chiLaw;
    for (unsigned int p = 0; p < chi.size(); ++p) {
      const double x = m_s[2 * p], y = m_s[2 * p + 1];
      double fx, fy, ox, oy;
      kernels::fm(x, y, u, fx, fy);
      kernels::omega(x, y, u, ox, oy);
      m_s[2 * p] += h * (fx + ox * chi[p]);
      m_s[2 * p + 1] += h * (fy + oy * chi[p]);
    }
    if (m_observer)
      m_observer->integrate(h);
  }
  return stamp;
}

Phase ActiveServo::phase() const { return m_law == ControlLaw::Active ? m_phases.phase() : Phase::Classical; }

double ActiveServo::sigmaSquared() const
{
  if (!m_observer || !m_measuredOnce)
    return 0;
  const vpColVector &sigma2 = m_observer->sigmaSquared();
  return sigma2.sum() / sigma2.size();
}
} // namespace visp_active
