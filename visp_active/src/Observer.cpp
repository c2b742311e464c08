#include <visp_active/Observer.h>
#include <visp_active/Checks.h>
#include <visp_active/SfmModel.h>

#include "PointKernels.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace visp_active
{
namespace
{
// Below this excitation the direction n = Omega_i^T / sigma_i is numerically meaningless.
constexpr double kSigmaFloor = 1e-12;
} // namespace

Observer::Observer(double alpha, double d) : m_alpha(alpha), m_d(d)
{
  if (!(alpha > 0) || !std::isfinite(alpha))
    throw std::invalid_argument("Observer: alpha must be a positive finite gain, got " + formatNumber(alpha));
  if (!(d > 0) || !std::isfinite(d))
    throw std::invalid_argument("Observer: d must be a positive finite gain, got " + formatNumber(d));
}

void Observer::initialize(const vpColVector &sHat0, const vpColVector &chiHat0)
{
  const unsigned int n = SfmModel::pointCount(sHat0);
  if (chiHat0.size() != n) {
    std::ostringstream msg;
    msg << "Observer::initialize: chiHat0 has " << chiHat0.size() << " entries, sHat0 has " << n << " points";
    throw std::invalid_argument(msg.str());
  }
  for (unsigned int i = 0; i < n; ++i)
    if (!(chiHat0[i] > 0) || !std::isfinite(chiHat0[i])) {
      std::ostringstream msg;
      msg << "Observer::initialize: chiHat0[" << i << "] = " << chiHat0[i]
          << " is not a positive inverse depth (point in front of the camera)";
      throw std::invalid_argument(msg.str());
    }
  m_sHat = sHat0;
  m_chiHat = chiHat0;
  m_xi.resize(2 * n, true);
  m_sigma2.resize(n, true);
  m_sHatDot.resize(2 * n, true);
  m_chiHatDot.resize(n, true);
  m_chiHatModelDot.resize(n, true);
  m_chiHatRate.resize(n, true);
  m_omega.resize(2 * n, true);
}

void Observer::gainEntries(unsigned int i, double &h00, double &h01, double &h11) const
{
  const double sigma = std::sqrt(m_sigma2[i]);
  if (sigma < kSigmaFloor) {
    h00 = h11 = m_d;
    h01 = 0;
    return;
  }
  const double nx = m_omega[2 * i] / sigma, ny = m_omega[2 * i + 1] / sigma;
  const double hn = 2 * std::sqrt(m_alpha) * sigma; // critical damping along n
  h00 = hn * nx * nx + m_d * (1 - nx * nx);
  h01 = (hn - m_d) * nx * ny;
  h11 = hn * ny * ny + m_d * (1 - ny * ny);
}

void Observer::computeDerivatives(const vpColVector &s, const vpColVector &u, double innovationWeight)
{
  if (m_chiHat.size() == 0)
    throw std::logic_error("Observer::computeDerivatives called before initialize");
  SfmModel::checkSizes(s, &m_chiHat, u, "Observer::computeDerivatives");
  const unsigned int n = m_chiHat.size();
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1], chi = m_chiHat[i];
    double ox, oy, fmx, fmy;
    kernels::omega(x, y, u.data, ox, oy);
    kernels::fm(x, y, u.data, fmx, fmy);
    m_omega[2 * i] = ox;
    m_omega[2 * i + 1] = oy;
    m_sigma2[i] = ox * ox + oy * oy;
    const double xix = x - m_sHat[2 * i], xiy = y - m_sHat[2 * i + 1];
    m_xi[2 * i] = xix;
    m_xi[2 * i + 1] = xiy;
    double h00, h01, h11;
    gainEntries(i, h00, h01, h11);
    const double w = innovationWeight;
    m_sHatDot[2 * i] = fmx + ox * chi + w * (h00 * xix + h01 * xiy); // eq. (2), first row
    m_sHatDot[2 * i + 1] = fmy + oy * chi + w * (h01 * xix + h11 * xiy);
    m_chiHatModelDot[i] = kernels::fu(x, y, chi, u.data);
    const double innovation = m_alpha * (ox * xix + oy * xiy);
    m_chiHatRate[i] = m_chiHatModelDot[i] + innovation;
    m_chiHatDot[i] = m_chiHatModelDot[i] + w * innovation; // eq. (2), second row
  }
}

void Observer::integrate(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("Observer::integrate: dt must be positive, got " + formatNumber(dt));
  for (unsigned int r = 0; r < m_sHat.size(); ++r)
    m_sHat[r] += dt * m_sHatDot[r];
  for (unsigned int i = 0; i < m_chiHat.size(); ++i)
    m_chiHat[i] += dt * m_chiHatDot[i];
}

vpMatrix Observer::gain(unsigned int i) const
{
  if (i >= m_chiHat.size())
    throw std::out_of_range("Observer::gain: point " + std::to_string(i) + " out of range (N = " +
                            std::to_string(m_chiHat.size()) + ")");
  double h00, h01, h11;
  gainEntries(i, h00, h01, h11);
  vpMatrix H(2, 2);
  H[0][0] = h00;
  H[0][1] = H[1][0] = h01;
  H[1][1] = h11;
  return H;
}
} // namespace visp_active
