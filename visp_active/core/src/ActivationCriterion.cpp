#include <visp_active/core/ActivationCriterion.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/core/SecondOrderIbvs.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace visp_active
{
ActivationCriterion::ActivationCriterion(Mode mode, double thresholdOn, double thresholdOff, double alpha)
  : m_mode(mode), m_on(thresholdOn), m_off(thresholdOff), m_sqrtAlpha(std::sqrt(alpha))
{
  if (!(thresholdOff > 0 && thresholdOff < 1))
    throw std::invalid_argument("active.threshold_off must lie in (0, 1), got " + formatNumber(thresholdOff));
  if (!(thresholdOn >= thresholdOff && thresholdOn < 1))
    throw std::invalid_argument("active.threshold_on must lie in [active.threshold_off, 1), got " +
                                formatNumber(thresholdOn));
  requirePositive(alpha, "ActivationCriterion: alpha");
}

bool ActivationCriterion::update(const vpColVector &predictedError, const vpColVector &xi, const vpColVector &chiHat,
                                 const vpColVector &chi)
{
  const bool wasActive = m_active;
  m_restarted = false;
  switch (m_mode) {
  case Mode::Always:
    m_indicator = 1;
    m_active = true;
    break;
  case Mode::Oracle: {
    if (chi.size() == 0 || chi.size() != chiHat.size())
      throw std::invalid_argument("ActivationCriterion: the oracle needs chi and chiHat of equal, non-zero size");
    double error = 0;
    for (unsigned int i = 0; i < chi.size(); ++i)
      error += (chi[i] - chiHat[i]) * (chi[i] - chiHat[i]);
    m_indicator = m_errorEstimate = std::sqrt(error) / chi.frobeniusNorm();
    m_active = m_active ? m_indicator >= m_off : m_indicator > m_on;
    break;
  }
  case Mode::Excitation: {
    const unsigned int n = predictedError.size();
    if (xi.size() != 2 * n || chiHat.size() != n)
      throw std::invalid_argument("ActivationCriterion: predictedError and chiHat need N entries and xi 2N");
    m_errorEstimate = 0;
    for (unsigned int i = 0; i < n; ++i)
      m_errorEstimate =
          std::max(m_errorEstimate, m_sqrtAlpha * std::hypot(xi[2 * i], xi[2 * i + 1]) / std::abs(chiHat[i]));
    if (!m_active && m_errorEstimate > m_on) {
      m_active = m_restarted = true; // the estimate is poor again: its predicted error restarts from 1
      m_indicator = 1;
      break;
    }
    m_indicator = 0;
    for (unsigned int i = 0; i < n; ++i)
      m_indicator = std::max(m_indicator, predictedError[i]);
    if (m_active && m_indicator < m_off)
      m_active = false;
    break;
  }
  }
  if (m_active && !wasActive)
    ++m_reactivations;
  return m_active;
}

std::string ActivationCriterion::modeName(Mode mode)
{
  switch (mode) {
  case Mode::Excitation:
    return "excitation";
  case Mode::Oracle:
    return "oracle";
  case Mode::Always:
    return "always";
  }
  return "";
}

ActivationCriterion::Mode ActivationCriterion::modeFromName(const std::string &name)
{
  for (Mode m : {Mode::Excitation, Mode::Oracle, Mode::Always})
    if (modeName(m) == name)
      return m;
  throw std::invalid_argument("unknown activation criterion '" + name + "': expected excitation, oracle or always");
}
} // namespace visp_active
