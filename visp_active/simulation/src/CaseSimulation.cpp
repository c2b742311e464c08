#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/internal/ExclusiveUse.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>


namespace visp_active
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const Scenario &validated(const Scenario &scenario)
{
  scenario.validate();
  return scenario;
}

void append(std::vector<double> &dst, const vpColVector &v) { dst.insert(dst.end(), v.data, v.data + v.size()); }

double distance(const vpColVector &a, const vpColVector &b)
{
  double sum = 0;
  for (unsigned int i = 0; i < a.size(); ++i)
    sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

Case checkedCase(Case c)
{
  if (static_cast<int>(c) < 1 || static_cast<int>(c) > 4)
    throw std::invalid_argument("CaseSimulation: case must be 1 (active), 2 (observer), 3 (constant) or 4 (truth)");
  return c;
}

vpColVector desired(const Scenario &scenario, bool depths)
{
  vpColVector s, chi;
  scenario.project(scenario.cdMo, s, chi); // validated: every point in front
  return depths ? chi : s;
}
} // namespace

std::string caseName(Case c)
{
  switch (c) {
  case Case::Active:
    return "active";
  case Case::Observer:
    return "observer";
  case Case::Constant:
    return "constant";
  case Case::Truth:
    return "truth";
  }
  return "";
}

ControlLaw caseLaw(Case c) { return c == Case::Active ? ControlLaw::Active : ControlLaw::Classical; }

DepthSource caseDepthSource(Case c)
{
  switch (c) {
  case Case::Constant:
    return DepthSource::Constant;
  case Case::Truth:
    return DepthSource::External;
  default:
    return DepthSource::Observer;
  }
}

bool CaseSimulation::measure(const vpHomogeneousMatrix &cMo)
{
  if (!m_sensor->measure(cMo, m_measured))
    return false;
  // Every measurement is checked where it enters the loop: a sensor made for another target
  // (another point count) would otherwise be read and predicted past its end.
  if (m_measured.size() != m_sTrue.size())
    throw std::invalid_argument("CaseSimulation: the sensor measured " + std::to_string(m_measured.size() / 2) +
                                " points, the scenario has " + std::to_string(m_sTrue.size() / 2) +
                                ": a sensor made for another target");
  return true;
}

CaseSimulation::CaseSimulation(const Scenario &scenario, Case c, std::shared_ptr<FeatureSensor> sensor,
                               std::shared_ptr<Robot> robot, std::shared_ptr<SequenceRecorder> recorder)
  : m_scenario(validated(scenario)), m_case(checkedCase(c)),
    m_sensor(sensor ? std::move(sensor) : std::make_shared<GeometricSensor>(scenario, scenario.geometricRate)),
    m_robot(robotOrUnreachable(std::move(robot))), m_recorder(std::move(recorder)),
    m_servo(desired(scenario, false), desired(scenario, true), caseLaw(c), caseDepthSource(c), scenario),
    m_zeroTwist(6, 0.0), m_jitterRng(scenario.simulationSeed),
    m_steps(static_cast<unsigned int>(std::lround(scenario.duration / scenario.dt))), m_period(scenario.dt),
    m_settledSince(kNaN)
{
  const double latency = scenario.cameraLatency;
  m_metrics.nuFloor = m_sensor->errorFloor(scenario.cdMo);
  checkRecorder();
  m_servo.setMeasurementPeriod(m_sensor->period());
  if (latency > 0) { // the frames exposed within one latency, and two more
    const double interval = std::max(m_sensor->period(), (1 - scenario.periodJitter) * scenario.dt);
    m_pendingSlots = static_cast<unsigned int>(std::ceil(latency / interval)) + 2;
    m_pending.assign(static_cast<size_t>(m_pendingSlots) * (1 + 2 * scenario.pointCount()), 0.0);
  }
  m_metrics.reserve(scenario.dt * (1 - scenario.periodJitter));
  const size_t samples = scenario.recordEvery ? m_steps / scenario.recordEvery + 1 : 0, n = scenario.pointCount();
  m_log.pointCount = static_cast<unsigned int>(n);
  m_log.robot = robotKindName(scenario.robot.kind);
  if (m_robot)
    m_log.robot = m_robot->name();
  for (auto *v : {&m_log.t, &m_log.nu, &m_log.nuTrue, &m_log.zNorm, &m_log.indicator})
    v->reserve(samples);
  for (auto *v : {&m_log.phase, &m_log.active, &m_log.frame})
    v->reserve(samples);
  m_log.u.reserve(6 * samples);
  m_log.pose.reserve(6 * samples);
  m_log.s.reserve(2 * n * samples);
  m_log.sTrue.reserve(2 * n * samples);
  m_log.chi.reserve(n * samples);
  m_log.chiHat.reserve(n * samples);
  if (samples > 0 && m_robot && m_robot->jointPositions().size() > 0) {
    m_log.joints.reserve(6 * samples);
    m_log.jointMargins.reserve(6 * samples);
  }
  m_log.status = "running";
  m_log.tSwitch = m_log.tClassical = m_log.tLost = m_log.minJointMargin = kNaN;
  if (!m_robot) {
    finish("unreachable", m_unreachable);
    return;
  }
  recordJointMargins();
}

void CaseSimulation::checkRecorder() const
{
  if (!m_recorder)
    return;
  const Sequence header = m_recorder->sequence();
  const auto differ = [](const vpArray2D<double> &a, const vpArray2D<double> &b) {
    return a.getRows() != b.getRows() || a.getCols() != b.getCols() || !std::equal(a.data, a.data + a.size(), b.data);
  };
  const char *what = nullptr;
  if (header.periodCount() > 0 || header.frameCount() > 0 || header.poseCount() > 0)
    what = "holds rows already: a recorder records one run";
  else if (differ(header.points, m_scenario.points))
    what = "target.points are not the scenario's";
  else if (differ(header.desiredFeatures, m_servo.desiredFeatures()))
    what = "desired.features are not the scenario's (its projection at poses.desired)";
  else if (header.desiredDepths.size() && differ(header.desiredDepths, desired(m_scenario, true)))
    what = "desired.depths are not the scenario's";
  else if (header.dt != m_scenario.dt)
    what = "control.dt is not the scenario's simulation.dt";
  else if (header.latency != m_scenario.cameraLatency)
    what = "camera.latency is not the scenario's";
  else if (header.rate != m_sensor->rate())
    what = "camera.rate is not the sensor's";
  else if (header.servo && header.servo->keyValues() != m_scenario.keyValues())
    what = "[servo] settings are not the scenario's: the replay would run another servo";
  else if (m_recorder->frames() == SequenceRecorder::Frames::Images && m_sensor->mode() != "image")
    what = "records images, and the sensor has none (a geometric sensor): record its corners (Frames::Corners)";
  if (what)
    throw std::invalid_argument(std::string("CaseSimulation: the recorder of ") + m_recorder->folder() + ": its " +
                                what);
}

void CaseSimulation::recordFrame(double t, bool found)
{
  if (m_recorder->frames() == SequenceRecorder::Frames::Corners) {
    if (found)
      m_recorder->frame(t, m_measured);
    return;
  }
  bool written = false;
  try {
    written = m_sensor->writeFrame(m_recorder->nextImagePath());
  } catch (const std::system_error &e) { // named as the recording's image, not the hidden folder it is written in
    throw std::system_error(e.code(), m_recorder->folder() + "/" + m_recorder->nextImageName());
  }
  if (written)
    m_recorder->imageFrame(t); // found or not: the replay searches it again
}

std::shared_ptr<Robot> CaseSimulation::robotOrUnreachable(std::shared_ptr<Robot> robot)
{
  if (robot)
    return robot;
  try {
    return makeRobot(m_scenario.robot, m_scenario.cMo);
  } catch (const UnreachablePose &err) {
    m_unreachable = err.what();
    return nullptr;
  }
}

void CaseSimulation::recordJointMargins()
{
  const vpColVector margins = m_robot->jointMargins();
  for (unsigned int j = 0; j < margins.size(); ++j)
    if (!(margins[j] >= m_log.minJointMargin)) { // NaN at first
      m_log.minJointMargin = margins[j];
      m_log.minMarginJoint = static_cast<int>(j);
    }
}

double CaseSimulation::nextPeriod()
{
  const double dt = m_scenario.dt, j = m_scenario.periodJitter;
  if (j == 0)
    return dt;
  return dt * std::uniform_real_distribution<double>(1 - j, 1 + j)(m_jitterRng);
}

void CaseSimulation::deliver(double t, vpColVector &s, double &stamp, bool &fresh)
{
  // the oldest frame on its way whose latency has passed
  if (m_pendingCount == 0)
    return;
  const unsigned int stride = 1 + m_sTrue.size();
  const double *slot = &m_pending[static_cast<size_t>((m_pendingHead + m_pendingSlots - m_pendingCount) % m_pendingSlots) * stride];
  if (slot[0] + m_scenario.cameraLatency > t + 1e-9 * std::max(1.0, t))
    return;
  stamp = slot[0];
  s.resize(m_sTrue.size(), false);
  std::copy(slot + 1, slot + stride, s.data);
  --m_pendingCount;
  fresh = true;
}

bool CaseSimulation::step()
{
  if (m_log.status != "running")
    return false;
  const double t = m_time; // k dt + the sum of the periods' departures from dt: the servo's own clock
  if (!seeTheTarget(t))
    return false;
  double stamp = t;
  const bool fresh = sense(t, stamp);
  const vpColVector &u = m_robot->velocity(); // the twist executed over this period (changes in advance())
  recordPeriod(t, u);
  control(t, fresh, stamp, u);
  const double nu = account(t, fresh, u);
  if (ended(t, nu, u))
    return false;
  advance();
  return true;
}

bool CaseSimulation::seeTheTarget(double t)
{
  if (m_robot->stopped()) {
    std::ostringstream msg;
    msg << m_robot->message() << " at t = " << t << " s";
    finish(m_robot->status(), msg.str());
    return false;
  }
  m_scenario.seenFrom(m_robot->cMo(), t, m_cMoSeen); // from the target, moved or not
  const int behind = m_scenario.project(m_cMoSeen, m_sTrue, m_chi); // ground truth
  if (behind >= 0) {
    std::ostringstream msg;
    msg << "point " << behind << " went behind the camera at t = " << t << " s";
    finish("point_behind_camera", msg.str());
    return false;
  }
  return true;
}

bool CaseSimulation::sense(double t, double &stamp)
{
  const bool due = !m_servo.targetLost() &&
                   (m_k == 0 || m_sensor->frameDueAt(t - m_period, t)); // exposed at this step
  bool fresh = false;
  if (due) {
    if (m_servo.measured())
      m_sensor->predict(m_servo.predictedFeatures()); // s + L u dt from the last period
    const bool found = measure(m_cMoSeen);
    if (m_recorder)
      recordFrame(t, found);
    if (m_pendingSlots == 0)
      fresh = found;
    else if (found)
      sendOnItsWay(t);
  }
  if (m_pendingSlots > 0)
    deliver(t, m_measured, stamp, fresh);
  return fresh;
}

void CaseSimulation::sendOnItsWay(double t)
{
  // a full ring drops its oldest frame
  const unsigned int stride = 1 + m_sTrue.size();
  double *slot = &m_pending[static_cast<size_t>(m_pendingHead) * stride];
  slot[0] = t;
  std::copy(m_measured.data, m_measured.data + m_measured.size(), slot + 1);
  m_pendingHead = (m_pendingHead + 1) % m_pendingSlots;
  m_pendingCount = std::min(m_pendingCount + 1, m_pendingSlots);
}

void CaseSimulation::recordPeriod(double t, const vpColVector &u)
{
  if (!m_recorder)
    return;
  m_recorder->period(t, m_period, u);
  if (m_recorder->poses())
    m_recorder->pose(t, m_cMoSeen);
}

void CaseSimulation::control(double t, bool fresh, double stamp, const vpColVector &u)
{
  m_servo.setTrueDepths(m_chi);
  if (m_robot->motionLimits(m_limits)) {
    m_servo.setMotionLimits(m_limits);
    if (m_recorder)
      m_recorder->limits(t, m_limits); // after the period's row: what a replay gives the servo
  }
  if (fresh)
    m_servo.update(m_measured, stamp, u, m_period);
  else
    m_servo.update(u, m_period);
}

double CaseSimulation::account(double t, bool fresh, const vpColVector &u)
{
  const double nu = m_servo.measured() ? distance(m_servo.lastMeasurement(), m_servo.desiredFeatures()) : kNaN;
  const double nuTrue = distance(m_sTrue, m_servo.desiredFeatures());
  const double z = distance(m_chi, m_servo.chiHat());
  m_metrics.add(t, nu, nuTrue, z, m_servo.active(), u, m_servo.phase() == Phase::Norm);
  if (m_scenario.recordEvery && m_k % m_scenario.recordEvery == 0)
    record(t, nu, nuTrue, z, fresh, u, m_cMoSeen);
  return nu;
}

bool CaseSimulation::ended(double t, double nu, const vpColVector &u)
{
  if (m_servo.status() == ServoStatus::Diverged) {
    finish("diverged", m_servo.message());
    return true;
  }
  const bool lost = m_servo.targetLost(), atRest = lost && u.frobeniusNorm() < 1e-4;
  if (converged(t, nu, u)) {
    m_metrics.earlyStop = true;
    finish("completed", "converged: stopped early at t = " + formatNumber(t) + " s");
    return true;
  }
  if (!atRest && m_k != m_steps)
    return false;
  std::ostringstream msg;
  if (!m_servo.measured() && !lost) { // the servo waited for a first frame that never came
    msg << "the target was never detected in the " << t << " s of the run (tracking.startup_timeout = 0: the servo "
        << "waits for it)";
    finish("target_lost", msg.str());
    return true;
  }
  if (lost) {
    msg << (m_servo.measured() ? "no measurement since t = " + formatNumber(m_servo.lastMeasurementTime()) + " s"
                               : std::string("the target was never detected"))
        << "; declared lost at t = " << m_servo.lostTime() << " s" << (atRest ? ", camera at rest at t = " : ", t = ")
        << t << " s";
  }
  finish(lost ? "target_lost" : "completed", msg.str());
  return true;
}

void CaseSimulation::advance()
{
  m_period = nextPeriod();
  m_robot->move(m_period);
  m_robot->setVelocity(m_servo.command());
  recordJointMargins();
  ++m_k;
  m_timeOffset += m_period - m_scenario.dt;
  m_time = m_k * m_scenario.dt + m_timeOffset;
}

ExclusiveUse CaseSimulation::takeForThisThread()
{
  return ExclusiveUse({this, &m_log, &m_servo, m_servo.observer(), &m_servo.switching(), &m_servo.criterion(),
                       &m_servo.projection(), &m_servo.orbit(),
                       m_sensor.get(), m_robot.get(), m_recorder.get()},
                      "this CaseSimulation");
}

const CaseLog &CaseSimulation::run()
{
  const ExclusiveUse use = takeForThisThread();
  while (step()) {
  }
  return m_log;
}

unsigned int CaseSimulation::runSteps(unsigned int n)
{
  const ExclusiveUse use = takeForThisThread();
  unsigned int done = 0;
  while (done < n && step())
    ++done;
  return done;
}

bool CaseSimulation::run(const std::function<bool()> &keepGoing, unsigned int every)
{
  if (every == 0)
    throw std::invalid_argument("CaseSimulation::run: every must be at least 1 step");
  const ExclusiveUse use = takeForThisThread();
  while (runSteps(every) == every)
    if (!keepGoing())
      return false;
  return true;
}

void CaseSimulation::record(double t, double nu, double nuTrue, double z, bool fresh, const vpColVector &u,
                            const vpHomogeneousMatrix &cMo)
{
  const bool seen = m_servo.measured();
  m_log.t.push_back(t);
  m_log.nu.push_back(nu);
  m_log.nuTrue.push_back(nuTrue);
  m_log.zNorm.push_back(z);
  m_log.phase.push_back(static_cast<int>(m_servo.phase()));
  m_log.active.push_back(m_servo.active() ? 1 : 0);
  m_log.frame.push_back(fresh ? 1 : 0);
  m_log.indicator.push_back(m_case == Case::Active ? m_servo.activationIndicator() : kNaN);
  append(m_log.u, u);
  if (seen)
    append(m_log.s, m_servo.features());
  else
    m_log.s.insert(m_log.s.end(), m_sTrue.size(), kNaN);
  append(m_log.sTrue, m_sTrue);
  append(m_log.chi, m_chi);
  append(m_log.chiHat, m_servo.chiHat());
  cMo.extract(m_R); // the pose as vpPoseVector has it: translation, then theta u
  m_tu.buildFrom(m_R);
  for (unsigned int i = 0; i < 3; ++i)
    m_log.pose.push_back(cMo[i][3]);
  for (unsigned int i = 0; i < 3; ++i)
    m_log.pose.push_back(m_tu[i]);
  if (m_log.joints.capacity() > 0) {
    append(m_log.joints, m_robot->jointPositions());
    append(m_log.jointMargins, m_robot->jointMargins());
  }
}

bool CaseSimulation::converged(double t, double nu, const vpColVector &u)
{
  const double floor = m_metrics.nuFloor;
  const bool measured = floor > 0; // the sensor's error holds nu and the twist off zero: its floor is the goal
  const bool settled = m_scenario.earlyStop && t >= 3 && !(t < m_scenario.displacementTime) &&
                       m_servo.phase() == Phase::Classical && !m_servo.active() && !m_servo.braking() &&
                       (measured ? nu <= CaseMetrics::kFloorBand * floor
                                 : nu <= m_scenario.stopTolerance * m_metrics.nu0 &&
                                       u.frobeniusNorm() <= m_scenario.stopSpeed);
  if (!settled) {
    m_settledSince = kNaN;
    return false;
  }
  if (std::isnan(m_settledSince))
    startHold(t);
  const double held = t - m_settledSince;
  const int half = held < 0.5 * m_scenario.stopHold ? 0 : 1;
  m_holdNuSum[half] += nu;
  ++m_holdSteps[half];
  if (held < m_scenario.stopHold - 0.5 * m_scenario.dt)
    return false;
  if (!measured)
    return true;
  // At the floor, nu and the estimate stationary: their drift over the hold (nu: from its first
  // half's mean to its second's), kept up to the end of the run, would move nu by at most the
  // floor and the estimate by at most stopTolerance of itself. Otherwise, hold again from here.
  const double remaining = m_scenario.duration - t;
  const double nuDrift = std::abs(m_holdNuSum[1] / m_holdSteps[1] - m_holdNuSum[0] / m_holdSteps[0]) / (0.5 * held);
  const vpColVector &chiHat = m_servo.chiHat();
  const double chiDrift = (chiHat - m_settledChiHat).frobeniusNorm() / held;
  if (nuDrift * remaining <= floor && chiDrift * remaining <= m_scenario.stopTolerance * chiHat.frobeniusNorm())
    return true;
  startHold(t);
  return false;
}

void CaseSimulation::startHold(double t)
{
  m_settledSince = t;
  m_settledChiHat = m_servo.chiHat();
  m_holdNuSum[0] = m_holdNuSum[1] = 0;
  m_holdSteps[0] = m_holdSteps[1] = 0;
}

void CaseSimulation::finish(const std::string &status, const std::string &message)
{
  m_log.status = status;
  m_log.message = message;
  m_log.tSwitch = m_servo.switching().switchTime();
  m_log.tClassical = m_servo.switching().classicalTime();
  m_log.alignmentForced = m_servo.switching().alignmentForced();
  m_log.tLost = m_servo.lostTime();
  m_metrics.boundedPeriods = m_servo.boundedPeriods();
  m_metrics.excitationFallbacks = m_servo.excitationFallbacks();
  m_metrics.finish();
  if (m_recorder && m_recorder->periodCount())
    m_recorder->close();
  else if (m_recorder) // no control period ran (an unreachable pose): nothing a replay could take
    m_recorder->discard();
  m_metrics.converged = status == "completed" && m_metrics.nuFinal <= m_scenario.convergedTolerance * m_metrics.nu0;
  m_log.metrics = m_metrics;
}
} // namespace visp_active
