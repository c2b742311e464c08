#include <visp_active/core/AlignmentTask.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/core/SwitchingPhases.h>

#include "SmallLinearAlgebra.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace visp_active
{
namespace
{
// nu' below -0.05 nu per second: clearly decreasing, not at the turn where the estimate of nu' = e^T L u / nu
// may still be off in sign
constexpr double kDecreaseRate = 0.05;
} // namespace

std::string phaseName(Phase phase)
{
  switch (phase) {
  case Phase::Norm:
    return "norm";
  case Phase::Align:
    return "align";
  case Phase::Classical:
    return "classical";
  }
  return "";
}

SwitchingPhases::SwitchingPhases(double nuSwitch, double alignRatio, double nuFloor, bool alignWhenInactive)
  : m_nuSwitch(nuSwitch), m_alignRatio(alignRatio), m_nuFloor(nuFloor), m_alignWhenInactive(alignWhenInactive),
    m_switchTime(std::numeric_limits<double>::quiet_NaN()), m_classicalTime(std::numeric_limits<double>::quiet_NaN())
{
  requirePositive(nuSwitch, "SwitchingPhases: nuSwitch");
  if (!(alignRatio > 0 && alignRatio < 1))
    throw std::invalid_argument("SwitchingPhases: alignRatio must lie in (0, 1), got " + formatNumber(alignRatio));
  if (!(nuFloor > 0 && nuFloor < nuSwitch))
    throw std::invalid_argument("SwitchingPhases: nuFloor must lie in (0, nuSwitch), got " + formatNumber(nuFloor));
}

SwitchingPhases::SwitchingPhases(const ServoSettings &settings)
  : SwitchingPhases(settings.nuSwitch, settings.alignRatio, settings.nuFloor, settings.alignWhenInactive)
{
}

double SwitchingPhases::unreachableFraction(const vpColVector &e, const vpMatrix &L)
{
  if (L.getRows() != e.size() || L.getCols() != 6 || e.size() == 0)
    throw std::invalid_argument("SwitchingPhases::unreachableFraction: L must be " + std::to_string(e.size()) +
                                "x6 for e of " + std::to_string(e.size()) + " entries, got " +
                                std::to_string(L.getRows()) + "x" + std::to_string(L.getCols()));
  requireUsable(e, "SwitchingPhases::unreachableFraction: e");
  requireUsable(L, "SwitchingPhases::unreachableFraction: L");
  const unsigned int m = e.size();
  const double nu = std::sqrt(detail::dot(e.data, e.data, m));
  if (!(nu > 0))
    throw std::domain_error("SwitchingPhases::unreachableFraction: e = 0");
  // the residual of the least squares L c = e, c = L^+ e from the normal equations, row by row
  detail::Matrix6 G;
  detail::Vector6 g;
  detail::normalEquations(L, [&](unsigned int r) { return e[r]; }, G, g);
  detail::Vector6 c;
  if (!detail::solveSymmetric<6>(G, g, c)) {
    guardLinearAlgebra(); // L (nearly) rank deficient: ViSP's SVD
    return (e - L * (L.pseudoInverse() * e)).frobeniusNorm() / nu;
  }
  double residual = 0;
  for (unsigned int r = 0; r < m; ++r) {
    const double d = e[r] - detail::row(L, r).dot(c);
    residual += d * d;
  }
  return std::sqrt(residual) / nu;
}

Phase SwitchingPhases::update(double t, const vpColVector &e, const vpColVector &eDot, const vpMatrix &L, bool active)
{
  if (eDot.size() != e.size() || L.getRows() != e.size() || L.getCols() != 6)
    throw std::invalid_argument("SwitchingPhases::update: e has " + std::to_string(e.size()) + " entries, eDot " +
                                std::to_string(eDot.size()) + ", L is " + std::to_string(L.getRows()) + "x" +
                                std::to_string(L.getCols()));
  const double nu = std::sqrt(detail::dot(e.data, e.data, e.size()));
  if (m_phase != Phase::Norm && active && nu >= m_nuSwitch) {
    m_phase = Phase::Norm; // the estimate is poor again: the optimisation needs the null space of (4)
    ++m_reentries;
  }
  // once the optimisation is off, the alignment starts as soon as nu decreases: it keeps nu's
  // dynamics, so from a decreasing nu the decrease stays monotone across the phases that follow
  const bool decreasing = nu > 0 && detail::dot(e.data, eDot.data, e.size()) / nu < -kDecreaseRate * nu;
  if (m_phase == Phase::Norm && (nu < m_nuSwitch || (m_alignWhenInactive && !active && decreasing))) {
    m_phase = Phase::Align;
    if (std::isnan(m_switchTime))
      m_switchTime = t;
  }
  if (m_phase == Phase::Align) {
    const bool aligned = nu > 0 && AlignmentTask::perpendicularErrorNorm(e, eDot) <=
                                       (m_alignRatio + unreachableFraction(e, L)) *
                                           std::sqrt(detail::dot(eDot.data, eDot.data, eDot.size()));
    if (aligned || nu < m_nuFloor) {
      m_forced = m_forced || !aligned;
      m_phase = Phase::Classical;
      if (std::isnan(m_classicalTime))
        m_classicalTime = t;
    }
  }
  return m_phase;
}
} // namespace visp_active
