#include <visp_active/CaseSimulation.h>
#include <visp_active/InteractionMatrix.h>
#include <visp_active/SfmModel.h>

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

CaseSimulation::CaseSimulation(const Scenario &scenario, Case c)
  : m_scenario(validated(scenario)), m_case(c), m_ibvs(scenario.kp, scenario.kv), m_norm(scenario.kp, scenario.kv),
    m_align(scenario.kAlign), m_cost(scenario.k, scenario.kSigma, scenario.gamma, scenario.kd),
    m_criterion(scenario.activation, scenario.activationThreshold, scenario.alpha),
    m_phases(scenario.nuSwitch, scenario.alignRatio, scenario.nuFloor), m_cMo(scenario.cMo), m_u(6, 0.0),
    m_steps(static_cast<unsigned int>(std::lround(scenario.duration / scenario.dt)))
{
  if (static_cast<int>(c) < 1 || static_cast<int>(c) > 4)
    throw std::invalid_argument("CaseSimulation: case must be 1 (active), 2 (observer), 3 (constant) or 4 (truth)");
  m_scenario.project(m_scenario.cdMo, m_sStar, m_chiStar);
  m_scenario.project(m_cMo, m_s, m_chi);
  if (c == Case::Active || c == Case::Observer) {
    m_observer = std::make_unique<Observer>(scenario.alpha, scenario.d);
    m_observer->initialize(m_s, vpColVector(m_chi.size(), scenario.chiHat0)); // s_hat(0) = s(0)
  }
  const size_t samples = m_steps + 1, n = m_chi.size();
  m_log.pointCount = n;
  for (auto *v : {&m_log.t, &m_log.nu, &m_log.zNorm, &m_log.indicator})
    v->reserve(samples);
  m_log.phase.reserve(samples);
  m_log.active.reserve(samples);
  m_log.u.reserve(6 * samples);
  m_log.pose.reserve(6 * samples);
  m_log.s.reserve(2 * n * samples);
  m_log.chi.reserve(n * samples);
  m_log.chiHat.reserve(n * samples);
  m_log.status = "running";
  m_log.tSwitch = m_log.tClassical = kNaN;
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
  const vpColVector eDot = L * m_u;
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
  const double dt = m_scenario.dt;
  const int behind = m_scenario.project(m_cMo, m_s, m_chi);
  if (behind >= 0) {
    std::ostringstream msg;
    msg << "point " << behind << " went behind the camera at t = " << m_k * dt << " s";
    finish("point_behind_camera", msg.str());
    return false;
  }
  if (m_observer)
    m_observer->computeDerivatives(m_s, m_u);
  const vpColVector &chiLaw =
      m_observer ? m_observer->chiHat() : (m_case == Case::Constant ? m_chiStar : m_chi);
  const vpColVector e = m_s - m_sStar;

  vpColVector uDot;
  bool active = false;
  try {
    uDot = acceleration(e, chiLaw, active);
  } catch (const std::domain_error &err) {
    finish("diverged", err.what());
    return false;
  }

  m_log.t.push_back(m_k * dt);
  m_log.nu.push_back(e.frobeniusNorm());
  m_log.zNorm.push_back((m_chi - chiLaw).frobeniusNorm());
  m_log.phase.push_back(static_cast<int>(m_case == Case::Active ? m_phases.phase() : Phase::Classical));
  m_log.active.push_back(active ? 1 : 0);
  m_log.indicator.push_back(m_case == Case::Active ? m_criterion.indicator() : kNaN);
  append(m_log.u, m_u);
  append(m_log.s, m_s);
  append(m_log.chi, m_chi);
  append(m_log.chiHat, chiLaw);
  append(m_log.pose, vpColVector(vpPoseVector(m_cMo)));

  if (!allFinite(uDot) || !allFinite(chiLaw)) {
    finish("diverged", "non-finite acceleration or estimate at t = " + std::to_string(m_k * dt) + " s");
    return false;
  }
  if (m_k == m_steps) {
    finish("completed", "");
    return false;
  }
  m_cMo = vpExponentialMap::direct(m_u, dt).inverse() * m_cMo;
  m_u += dt * uDot;
  if (m_observer)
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
