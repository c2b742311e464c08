#include <visp_active/ActivationCriterion.h>
#include <visp_active/SecondOrderIbvs.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace visp_active
{
ActivationCriterion::ActivationCriterion(Mode mode, double threshold, double alpha)
  : m_mode(mode), m_threshold(threshold), m_sqrtAlpha(std::sqrt(alpha))
{
  if (!(threshold > 0 && threshold < 1))
    throw std::invalid_argument("ActivationCriterion: threshold must lie in (0, 1), got " + std::to_string(threshold));
  requirePositive(alpha, "ActivationCriterion: alpha");
}

bool ActivationCriterion::update(const vpColVector &sigma2, double dt, const vpColVector &chi,
                                 const vpColVector &chiHat)
{
  switch (m_mode) {
  case Mode::Always:
    m_indicator = 1;
    break;
  case Mode::Oracle: {
    if (chi.size() == 0 || chi.size() != chiHat.size())
      throw std::invalid_argument("ActivationCriterion: the oracle needs chi and chiHat of equal, non-zero size");
    m_indicator = (chi - chiHat).frobeniusNorm() / chi.frobeniusNorm();
    break;
  }
  case Mode::Excitation: {
    if (m_phi.size() != sigma2.size())
      m_phi.resize(sigma2.size(), true);
    m_indicator = 0;
    for (unsigned int i = 0; i < m_phi.size(); ++i) {
      m_indicator = std::max(m_indicator, (1 + m_phi[i]) * std::exp(-m_phi[i]));
      m_phi[i] += m_sqrtAlpha * std::sqrt(sigma2[i]) * dt;
    }
    break;
  }
  }
  m_active = m_indicator > m_threshold;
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
