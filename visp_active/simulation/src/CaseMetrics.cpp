#include <visp_active/simulation/CaseMetrics.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace visp_active
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
} // namespace

CaseMetrics::CaseMetrics()
  : nu0(kNaN), nuFinal(kNaN), nuTrueFinal(kNaN), tNu1pct(kNaN), tNuReached(kNaN), z0(kNaN), zFinal(kNaN), tZ10pct(kNaN), tZ20pct(kNaN),
    z3s(kNaN), tActiveEnd(kNaN), tEnd(kNaN), nuDecayRate(kNaN), nuRiseAfterNorm(kNaN), nuFloor(kNaN),
    m_firstMeasured(kNaN)
{
}

void CaseMetrics::add(double t, double nu, double nuTrue, double z, bool active, const vpColVector &u, bool normPhase)
{
  if (m_normEnded || !normPhase) { // from the first step outside law (4) on, whatever the phase after
    nuMonotoneAfterNorm = std::isfinite(nu) && (!m_normEnded || (nuMonotoneAfterNorm && nu <= m_previousNu));
    if (!m_normEnded) {
      nuRiseAfterNorm = std::isfinite(nu) ? 0 : kNaN;
      m_lowestNu = nu;
    } else if (std::isfinite(nuRiseAfterNorm) && std::isfinite(nu)) {
      m_lowestNu = std::min(m_lowestNu, nu);
      nuRiseAfterNorm = std::max(nuRiseAfterNorm, nu - m_lowestNu);
    } else {
      nuRiseAfterNorm = kNaN;
    }
    m_normEnded = true;
    m_previousNu = nu;
  }
  if (samples++ == 0) {
    z0 = z;
    if (z0 == 0)
      tZ10pct = tZ20pct = 0;
  }
  if (std::isfinite(nu)) {
    if (std::isnan(nu0))
      nu0 = nu;
    nuFinal = nu;
    if (std::isnan(tNu1pct) && nu < 0.01 * nu0)
      tNu1pct = t;
    if (std::isnan(tNuReached) && nu < std::max(0.01 * nu0, std::isnan(nuFloor) ? 0.0 : kFloorBand * nuFloor))
      tNuReached = t;
    if (nu > 0) {
      if (std::isnan(m_firstMeasured))
        m_firstMeasured = t;
      if (m_recent.size() == m_recent.capacity() && m_head > 0) {
        if (2 * m_head < m_recent.capacity()) // the window fills more than half: room for twice it
          m_recent.reserve(2 * m_recent.capacity());
        m_recent.erase(m_recent.begin(), m_recent.begin() + static_cast<std::ptrdiff_t>(m_head));
        m_head = 0;
      }
      m_recent.emplace_back(t, nu);
      while (m_recent[m_head].first < t - kDecayWindow)
        ++m_head;
    }
  }
  nuTrueFinal = nuTrue;
  zFinal = z;
  if (std::isnan(tZ10pct) && z < 0.1 * z0)
    tZ10pct = t;
  if (std::isnan(tZ20pct) && z < 0.2 * z0)
    tZ20pct = t;
  if (std::isnan(z3s) && t >= 3 - 1e-12)
    z3s = z;
  if (active)
    tActiveEnd = t;
  vMax = std::max(vMax, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
  wMax = std::max(wMax, std::sqrt(u[3] * u[3] + u[4] * u[4] + u[5] * u[5]));
  tEnd = t;
}

void CaseMetrics::reserve(double dt)
{
  if (dt > 0 && std::isfinite(dt))
    m_recent.reserve(2 * (static_cast<size_t>(std::ceil(kDecayWindow / dt)) + 2)); // twice the window: rare compactions
}

void CaseMetrics::finish()
{
  if (m_recent.size() - m_head < 2 || m_recent.back().first - m_firstMeasured < kDecayWindow)
    return;
  const auto &[t0, nu0] = m_recent[m_head];
  const auto &[t1, nu1] = m_recent.back();
  nuDecayRate = -std::log(nu1 / nu0) / (t1 - t0);
}
} // namespace visp_active
