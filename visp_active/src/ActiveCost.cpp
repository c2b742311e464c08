#include <visp_active/ActiveCost.h>
#include <visp_active/SecondOrderIbvs.h>
#include <visp_active/SfmModel.h>

#include <cmath>

namespace visp_active
{
ActiveCost::ActiveCost(double k, double kSigma, double gamma, double kd) : m_k(k), m_kSigma(kSigma), m_gamma(gamma), m_kd(kd)
{
  requirePositive(k, "ActiveCost: k");
  requirePositive(kSigma, "ActiveCost: kSigma");
  requirePositive(gamma, "ActiveCost: gamma");
  requirePositive(kd, "ActiveCost: kd");
}

double ActiveCost::value(const vpColVector &s, const vpColVector &u) const
{
  const double sigma2 = SfmModel::meanSigmaSquared(s, u);
  return m_kSigma * m_gamma * std::log((m_gamma + sigma2) / m_gamma) - 0.5 * m_kd * u.sumSquare();
}

vpColVector ActiveCost::gradient(const vpColVector &s, const vpColVector &u) const
{
  const double sigma2 = SfmModel::meanSigmaSquared(s, u);
  return SfmModel::meanSigmaSquaredGradient(s, u) * (m_kSigma * m_gamma / (m_gamma + sigma2)) - u * m_kd;
}

vpColVector ActiveCost::term(const vpColVector &s, const vpColVector &u, bool active) const
{
  if (active)
    return gradient(s, u) * m_k;
  SfmModel::checkSizes(s, nullptr, u, "ActiveCost::term");
  return u * (-m_k * m_kd);
}
} // namespace visp_active
