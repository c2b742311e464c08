#include <visp_active/CaseSimulation.h>
#include <visp_active/InteractionMatrix.h>
#include <visp_active/SfmModel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpPoseVector.h>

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

bool allFinite(const vpColVector &v)
{
  for (unsigned int i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      return false;
  return true;
}

void append(std::vector<double> &dst, const vpColVector &v) { dst.insert(dst.end(), v.data, v.data + v.size()); }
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

CaseSimulation::CaseSimulation(const Scenario &scenario, Case c, std::shared_ptr<FeatureSensor> sensor)
  : m_scenario(validated(scenario)), m_case(c), m_ibvs(scenario.kp, scenario.kv), m_norm(scenario.kp, scenario.kv),
    m_align(scenario.kAlign), m_cost(scenario.k, scenario.kSigma, scenario.gamma, scenario.kd),
    m_criterion(scenario.activation, scenario.activationThreshold, scenario.alpha),
    m_phases(scenario.nuSwitch, scenario.alignRatio, scenario.nuFloor),
    m_sensor(sensor ? std::move(sensor) : std::make_shared<GeometricSensor>(scenario)), m_cMo(scenario.cMo),
    m_u(6, 0.0), m_lastCorrection(-scenario.dt),
    m_steps(static_cast<unsigned int>(std::lround(scenario.duration / scenario.dt)))
{
  if (static_cast<int>(c) < 1 || static_cast<int>(c) > 4)
    throw std::invalid_argument("CaseSimulation: case must be 1 (active), 2 (observer), 3 (constant) or 4 (truth)");
  m_scenario.project(m_scenario.cdMo, m_sStar, m_chiStar);
  if (c == Case::Active || c == Case::Observer)
    m_observer = std::make_unique<Observer>(scenario.alpha, scenario.d); // initialised at the first measurement
  const size_t samples = m_steps + 1, n = m_chiStar.size();
  m_log.pointCount = n;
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
  m_log.status = "running";
  m_log.tSwitch = m_log.tClassical = m_log.tLost = kNaN;
}

vpColVector CaseSimulation::acceleration(const vpColVector &e, const vpColVector &chiLaw, bool &active)
{
  // Velocity of the chi the law uses, for L': the model part of the observer, 0 for chi*, f_u with the truth.
  vpColVector chiDot;
  switch (m_case) {
  case Case::Active:
  case Case::Observer:
    chiDot = m_observer->chiHatModelDot();
    break;
  case Case::Constant:
    chiDot.resize(chiLaw.size(), true);
    break;
  case Case::Truth:
    chiDot = SfmModel::fu(m_s, m_chi, m_u);
    break;
  }
  const vpMatrix L = InteractionMatrix::compute(m_s, chiLaw);
  m_eDot = L * m_u;
  const vpColVector &eDot = m_eDot;
  const vpMatrix Ldot = InteractionMatrix::derivative(m_s, chiLaw, eDot, chiDot);
  active = false;
  if (m_case != Case::Active)
    return m_ibvs.acceleration(e, L, Ldot, m_u);

  const double t = m_k * m_scenario.dt;
  const bool wantActive = m_criterion.update(m_observer->sigmaSquared(), m_scenario.dt, m_chi, chiLaw);
  switch (m_phases.update(t, e, eDot, L)) {
  case Phase::Norm:
    active = wantActive;
    m_norm.update(e, L, Ldot, m_u);
    if (active || !m_scenario.alignWhenInactive)
      return m_norm.acceleration(m_cost.term(m_s, m_u, active)); // eq. (4)
    return m_align.acceleration(m_norm, e, L, Ldot, m_u); // idle null space: keep e' along e
  case Phase::Align:
    m_norm.update(e, L, Ldot, m_u);
    return m_align.acceleration(m_norm, e, L, Ldot, m_u);
  case Phase::Classical:
    break;
  }
  return m_ibvs.acceleration(e, L, Ldot, m_u); // eq. (3)
}

bool CaseSimulation::step()
{
  if (m_log.status != "running")
    return false;
  const double dt = m_scenario.dt, t = m_k * dt;
  const int behind = m_scenario.project(m_cMo, m_sTrue, m_chi); // ground truth
  if (behind >= 0) {
    std::ostringstream msg;
    msg << "point " << behind << " went behind the camera at t = " << t << " s";
    finish("point_behind_camera", msg.str());
    return false;
  }
  vpColVector measured;
  const bool fresh = !m_braking && m_sensor->frameDue(m_k, dt) && m_sensor->measure(m_cMo, measured);
  if (fresh) {
    m_sMeasured = measured;
    m_lastMeasurement = t;
    if (m_observer && !m_measuredOnce)
      m_observer->initialize(measured, vpColVector(measured.size() / 2, m_scenario.chiHat0)); // s_hat(0) = s(0)
    m_measuredOnce = true;
  }
  if (!m_braking && t - m_lastMeasurement > m_scenario.lostTimeout) {
    m_braking = true;
    m_log.tLost = t;
  }
  if (fresh)
    m_s = m_sMeasured;
  else if (m_measuredOnce)
    m_s = m_sPredicted; // between measurements: s' = L(s, chi_law) u from the last one
  if (m_observer && m_measuredOnce) {
    // The observer runs on its model between measurements (s = s_hat: xi = 0); a measurement's
    // innovation covers the time since the previous one, at most a frame interval (period + dt, as
    // frames fall on control steps) so that the correction after dropped frames stays stable.
    const double weight = fresh ? std::min(t - m_lastCorrection, m_sensor->period() + dt) / dt : 1.0;
    m_observer->computeDerivatives(fresh ? m_s : m_observer->sHat(), m_u, weight);
    if (fresh)
      m_lastCorrection = t;
  }
  const vpColVector &chiLaw =
      m_observer ? (m_measuredOnce ? m_observer->chiHat() : vpColVector(m_chi.size(), m_scenario.chiHat0))
                 : (m_case == Case::Constant ? m_chiStar : m_chi);

  vpColVector uDot;
  bool active = false;
  if (m_braking || !m_measuredOnce) {
    uDot = m_u * -m_scenario.brakeRate;
  } else {
    try {
      uDot = acceleration(m_s - m_sStar, chiLaw, active);
    } catch (const std::domain_error &err) {
      finish("diverged", err.what());
      return false;
    }
  }

  m_log.t.push_back(t);
  m_log.nu.push_back(m_measuredOnce ? (m_sMeasured - m_sStar).frobeniusNorm() : kNaN);
  m_log.nuTrue.push_back((m_sTrue - m_sStar).frobeniusNorm());
  m_log.zNorm.push_back((m_chi - chiLaw).frobeniusNorm());
  m_log.phase.push_back(static_cast<int>(m_case == Case::Active ? m_phases.phase() : Phase::Classical));
  m_log.active.push_back(active ? 1 : 0);
  m_log.frame.push_back(fresh ? 1 : 0);
  m_log.indicator.push_back(m_case == Case::Active ? m_criterion.indicator() : kNaN);
  append(m_log.u, m_u);
  append(m_log.s, m_measuredOnce ? m_s : m_sTrue * kNaN);
  append(m_log.sTrue, m_sTrue);
  append(m_log.chi, m_chi);
  append(m_log.chiHat, chiLaw);
  append(m_log.pose, vpColVector(vpPoseVector(m_cMo)));

  if (!allFinite(uDot) || !allFinite(chiLaw)) {
    finish("diverged", "non-finite acceleration or estimate at t = " + std::to_string(t) + " s");
    return false;
  }
  const bool atRest = m_braking && m_u.frobeniusNorm() < 1e-4;
  if (atRest || m_k == m_steps) {
    std::ostringstream lost;
    if (m_braking) {
      lost << (m_measuredOnce ? "no measurement since t = " + std::to_string(m_lastMeasurement) + " s"
                              : std::string("the target was never detected"))
           << "; declared lost at t = " << m_log.tLost << " s" << (atRest ? ", camera at rest at t = " : ", t = ")
           << t << " s";
    }
    finish(m_braking ? "target_lost" : "completed", lost.str());
    return false;
  }
  if (m_measuredOnce && !m_braking)
    m_sPredicted = m_s + m_eDot * dt;
  m_cMo = vpExponentialMap::direct(m_u, dt).inverse() * m_cMo;
  m_u += dt * uDot;
  if (m_observer && m_measuredOnce)
    m_observer->integrate(dt);
  ++m_k;
  return true;
}

const CaseLog &CaseSimulation::run()
{
  while (step()) {
  }
  return m_log;
}

void CaseSimulation::finish(const std::string &status, const std::string &message)
{
  m_log.status = status;
  m_log.message = message;
  m_log.tSwitch = m_phases.switchTime();
  m_log.tClassical = m_phases.classicalTime();
  m_log.alignmentForced = m_phases.alignmentForced();
}
} // namespace visp_active
