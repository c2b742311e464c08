#include <visp_active/ActiveServo.h>
#include <visp_active/Checks.h>
#include <visp_active/InteractionMatrix.h>
#include <visp_active/SfmModel.h>

#include "PointKernels.h"

#include <algorithm>
#include <cmath>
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

void requireFinite(const vpColVector &v, const char *what)
{
  for (unsigned int i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw std::invalid_argument(std::string("ActiveServo: ") + what + " is not finite");
}
} // namespace

ActiveServo::ActiveServo(const vpColVector &sStar, const vpColVector &chiStar, ControlLaw law, DepthSource depth,
                         const ServoSettings &settings)
  : m_settings(validated(settings)), m_law(law), m_depth(depth), m_ibvs(settings.kp, settings.kv),
    m_norm(settings.kp, settings.kv), m_align(settings.kAlign),
    m_cost(settings.k, settings.kSigma, settings.gamma, settings.kd),
    m_criterion(settings.activation, settings.thresholdOn, settings.thresholdOff, settings.alpha),
    m_phases(settings.nuSwitch, settings.alignRatio, settings.nuFloor, settings.alignWhenInactive), m_sStar(sStar), m_chiStar(chiStar),
    m_uDot(6, 0.0), m_command(6, 0.0), m_lastCorrection(-settings.dt),
    m_lostTime(std::numeric_limits<double>::quiet_NaN())
{
  const unsigned int n = SfmModel::pointCount(sStar);
  if (n < 3)
    throw std::invalid_argument("ActiveServo: at least 3 points are needed to constrain the 6 DOF, got " +
                                std::to_string(n));
  requireFinite(sStar, "the desired features s*");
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
  m_r.resize(6);
  m_alignAcc.resize(6);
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
  m_chiTrue = chi;
}

const vpColVector &ActiveServo::update(const vpColVector &s, double stamp, const vpColVector &u)
{
  if (s.size() != m_sStar.size())
    throw std::invalid_argument("ActiveServo::update: the features have " + std::to_string(s.size()) +
                                " entries, s* has " + std::to_string(m_sStar.size()));
  if (!std::isfinite(stamp))
    throw std::invalid_argument("ActiveServo::update: the time stamp is not finite");
  return period(&s, stamp, u);
}

const vpColVector &ActiveServo::update(const std::vector<vpFeaturePoint> &s, double stamp, const vpColVector &u)
{
  return update(stackFeatures(s), stamp, u);
}

const vpColVector &ActiveServo::update(const vpColVector &u) { return period(nullptr, m_time, u); }

const vpColVector &ActiveServo::period(const vpColVector *s, double stamp, const vpColVector &u)
{
  if (u.size() != 6)
    throw std::invalid_argument("ActiveServo::update: the executed twist u must have 6 entries, got " +
                                std::to_string(u.size()));
  const double dt = m_settings.dt;
  m_time = m_k * dt;
  const bool fresh = s != nullptr;
  if (fresh) {
    m_sMeasured = *s;
    m_lastMeasurement = stamp;
    if (m_observer && !m_measuredOnce)
      m_observer->initialize(*s, vpColVector(s->size() / 2, m_settings.chiHat0)); // s_hat(0) = s(0)
    m_measuredOnce = true;
  }
  if (!m_braking && m_time - m_lastMeasurement > m_settings.lostTimeout) {
    m_braking = true;
    m_lostTime = m_time;
  }
  if (fresh)
    m_s = m_sMeasured;
  else if (m_measuredOnce)
    m_s = m_sPredicted; // between measurements: s' = L(s, chi_law) u from the last one
  if (m_observer && m_measuredOnce) {
    // The observer runs on its model between measurements (xi = 0). A measurement at every period
    // is eq. (2) itself; a slower one corrects the estimates for the time since the previous one
    // (Observer::correct, exact at any rate), at most a measurement interval (period + dt, as
    // measurements fall on control periods) so that the correction after dropped frames stays stable.
    if (!fresh)
      m_observer->predict(u);
    else if (m_measurementPeriod == 0)
      m_observer->computeDerivatives(m_s, u);
    else
      m_observer->correct(m_s, u, std::min(stamp - m_lastCorrection, m_measurementPeriod + dt));
    if (fresh)
      m_lastCorrection = stamp;
    m_chiLaw = m_observer->chiHat();
  } else if (m_depth == DepthSource::External) {
    if (m_chiTrue.size() == 0)
      throw std::logic_error("ActiveServo: DepthSource::External needs setTrueDepths() before update()");
    m_chiLaw = m_chiTrue;
  }

  m_active = false;
  if (braking()) {
    for (unsigned int k = 0; k < 6; ++k)
      m_uDot[k] = u[k] * -m_settings.brakeRate;
  } else {
    m_e.resize(m_s.size(), false);
    for (unsigned int r = 0; r < m_s.size(); ++r)
      m_e[r] = m_s[r] - m_sStar[r];
    lawAcceleration(u, fresh);
  }
  for (unsigned int k = 0; k < 6; ++k)
    m_command[k] = u[k] + dt * m_uDot[k];
  if (m_measuredOnce && !m_braking) {
    m_sPredicted.resize(m_s.size(), false);
    for (unsigned int r = 0; r < m_s.size(); ++r)
      m_sPredicted[r] = m_s[r] + m_eDot[r] * dt;
  }
  if (m_observer && m_measuredOnce)
    m_observer->integrate(dt);
  ++m_k;
  return m_command;
}

void ActiveServo::lawAcceleration(const vpColVector &u, bool fresh)
{
  bool wantActive = false;
  if (m_law == ControlLaw::Active) {
    wantActive = m_criterion.update(m_observer->sigmaSquared(), m_observer->xi(), m_chiLaw, m_settings.dt, m_chiTrue);
    if (wantActive && m_phases.phase() != Phase::Norm && m_e.frobeniusNorm() >= m_settings.nuSwitch) {
      // The optimisation resumes (SwitchingPhases re-enters the norm law): the estimate is poor
      // again, a target that moved, and the innovation carries the features' jump rather than depth
      // information, so the observer restarts from the measurement, keeping chi_hat.
      for (unsigned int i = 0; i < m_chiLaw.size(); ++i)
        if (!(m_chiLaw[i] > 0))
          throw std::domain_error("ActiveServo: the inverse-depth estimate of point " + std::to_string(i) +
                                  " diverged to " + formatNumber(m_chiLaw[i]));
      m_observer->initialize(m_s, m_observer->chiHat());
      m_observer->computeDerivatives(m_s, u);
      fresh = true; // the innovation held for L' restarts too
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
    if (fresh)
      for (unsigned int i = 0; i < n; ++i)
        m_innovationRate[i] = m_observer->chiHatDot()[i] - m_observer->chiHatModelDot()[i];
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

  switch (m_phases.update(m_time, m_e, m_eDot, m_L, wantActive)) {
  case Phase::Norm: {
    m_active = wantActive;
    m_norm.update(m_e, m_L, m_Ldot, u);
    m_cost.term(m_s, u, m_active, m_r);
    if (m_active)
      addSeed(u, m_r);
    else
      m_seeding = false;
    m_norm.acceleration(m_r, m_uDot); // eq. (4)
    // The swirl limiter: e turning about s* at w = |e_perp| / nu faster than swirl_limit is taken
    // over by the alignment law, fully at twice the limit (see ServoSettings::swirlLimit).
    const double limit = m_settings.swirlLimit;
    const double w = limit > 0 ? AlignmentTask::perpendicularErrorNorm(m_e, m_eDot) / m_norm.nu() : 0;
    const double beta = limit > 0 ? std::clamp((w - limit) / limit, 0.0, 1.0) : 0;
    if (beta > 0) {
      m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, m_alignAcc);
      for (unsigned int k = 0; k < 6; ++k)
        m_uDot[k] = m_uDot[k] * (1 - beta) + m_alignAcc[k] * beta;
    }
    return;
  }
  case Phase::Align:
    m_norm.update(m_e, m_L, m_Ldot, u);
    return m_align.acceleration(m_norm, m_e, m_L, m_Ldot, u, m_uDot);
  case Phase::Classical:
    break;
  }
  m_ibvs.acceleration(m_e, m_L, m_Ldot, u, m_uDot); // eq. (3)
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

Phase ActiveServo::phase() const { return m_law == ControlLaw::Active ? m_phases.phase() : Phase::Classical; }

double ActiveServo::sigmaSquared() const
{
  if (!m_observer || !m_measuredOnce)
    return 0;
  const vpColVector &sigma2 = m_observer->sigmaSquared();
  return sigma2.sum() / sigma2.size();
}
} // namespace visp_active
