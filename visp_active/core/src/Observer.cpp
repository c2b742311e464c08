#include <visp_active/core/Observer.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/core/SfmModel.h>

#include "PointKernels.h"

#include <algorithm>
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
  for (unsigned int r = 0; r < sHat0.size(); ++r)
    if (!std::isfinite(sHat0[r]))
      throw std::invalid_argument("Observer::initialize: sHat0 is not finite");
  m_sHat = sHat0;
  m_chiHat = chiHat0;
  for (vpColVector *v : {&m_xi, &m_sHatDot, &m_omega, &m_pxi, &m_pxiDot})
    v->resize(2 * n, true);
  for (vpColVector *v : {&m_sigma2, &m_chiHatDot, &m_chiHatModelDot, &m_chiHatStep, &m_pz, &m_pzDot, &m_predicted})
    v->resize(n, true);
  resetPredictedError();
}

void Observer::resetPredictedError()
{
  m_pxi = 0;
  m_pz = 1;
  m_predicted = 1;
  m_pxiDot = 0;
  m_pzDot = 0;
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

void Observer::computeDerivatives(const vpColVector &s, const vpColVector &u) { evaluate(s, u, Step::Measured, 0); }

void Observer::predict(const vpColVector &u)
{
  if (m_chiHat.size() == 0)
    throw std::logic_error("Observer::predict called before initialize");
  evaluate(m_sHat, u, Step::Predicted, 0);
}

void Observer::correct(const vpColVector &s, const vpColVector &u, double interval)
{
  if (!(interval > 0) || !std::isfinite(interval))
    throw std::invalid_argument("Observer::correct: the interval must be a positive time, got " +
                                formatNumber(interval));
  evaluate(s, u, Step::Corrected, interval);
}

void Observer::evaluate(const vpColVector &s, const vpColVector &u, Step step, double interval)
{
  if (m_chiHat.size() == 0)
    throw std::logic_error("Observer: computeDerivatives or correct called before initialize");
  SfmModel::checkSizes(s, &m_chiHat, u, "Observer");
  const unsigned int n = m_chiHat.size();
  const double sqrtAlpha = std::sqrt(m_alpha);
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1];
    double ox, oy, fmx, fmy;
    kernels::omega(x, y, u.data, ox, oy);
    kernels::fm(x, y, u.data, fmx, fmy);
    m_omega[2 * i] = ox;
    m_omega[2 * i + 1] = oy;
    m_sigma2[i] = ox * ox + oy * oy;
    const double xix = step == Step::Predicted ? 0.0 : x - m_sHat[2 * i];
    const double xiy = step == Step::Predicted ? 0.0 : y - m_sHat[2 * i + 1];
    m_xi[2 * i] = xix;
    m_xi[2 * i + 1] = xiy;
    double h00, h01, h11;
    gainEntries(i, h00, h01, h11);
    double innovation = 0; // of chi_hat, per second
    if (step == Step::Corrected) {
      // the exact discrete correction of the interval T (see the class description)
      const double T = interval, sigma = std::sqrt(m_sigma2[i]), kappa = sqrtAlpha * sigma * T;
      const double gn = -std::expm1(-2 * kappa), gd = -std::expm1(-m_d * T);
      const double shrink = kappa > 1e-12 ? -std::expm1(-kappa) / kappa : 1.0; // (1 - e^-kappa) / kappa
      const double alphaEff = m_alpha * shrink * shrink;
      double g00 = gd, g01 = 0, g11 = gd;
      if (sigma >= kSigmaFloor) {
        const double nx = ox / sigma, ny = oy / sigma;
        g00 = gn * nx * nx + gd * (1 - nx * nx);
        g01 = (gn - gd) * nx * ny;
        g11 = gn * ny * ny + gd * (1 - ny * ny);
      }
      m_sHat[2 * i] += g00 * xix + g01 * xiy;
      m_sHat[2 * i + 1] += g01 * xix + g11 * xiy;
      const double jump = alphaEff * T * (ox * xix + oy * xiy);
      m_chiHat[i] += jump;
      innovation = jump / T;
      // the predicted error takes the same correction
      const double pxx = m_pxi[2 * i], pxy = m_pxi[2 * i + 1];
      m_pz[i] -= alphaEff * T * (ox * pxx + oy * pxy);
      m_pxi[2 * i] -= g00 * pxx + g01 * pxy;
      m_pxi[2 * i + 1] -= g01 * pxx + g11 * pxy;
    }
    const double chi = m_chiHat[i];
    m_chiHatModelDot[i] = kernels::fu(x, y, chi, u.data);
    const double a = 2 * u[2] * chi + y * u[3] - x * u[4]; // d f_u / d chi
    const double pxx = m_pxi[2 * i], pxy = m_pxi[2 * i + 1], pz = m_pz[i];
    if (step == Step::Measured) {
      m_sHatDot[2 * i] = fmx + ox * chi + (h00 * xix + h01 * xiy); // eq. (2), first row
      m_sHatDot[2 * i + 1] = fmy + oy * chi + (h01 * xix + h11 * xiy);
      innovation = m_alpha * (ox * xix + oy * xiy);
      m_chiHatDot[i] = m_chiHatModelDot[i] + innovation; // eq. (2), second row
      m_chiHatStep[i] = m_chiHatDot[i];
      m_pxiDot[2 * i] = ox * pz - (h00 * pxx + h01 * pxy);
      m_pxiDot[2 * i + 1] = oy * pz - (h01 * pxx + h11 * pxy);
      m_pzDot[i] = a * pz - m_alpha * (ox * pxx + oy * pxy);
    } else {
      m_sHatDot[2 * i] = fmx + ox * chi; // the model: the innovation is 0 or already applied
      m_sHatDot[2 * i + 1] = fmy + oy * chi;
      m_chiHatDot[i] = m_chiHatModelDot[i] + innovation;
      m_chiHatStep[i] = m_chiHatModelDot[i];
      m_pxiDot[2 * i] = ox * pz;
      m_pxiDot[2 * i + 1] = oy * pz;
      m_pzDot[i] = a * pz;
    }
  }
  if (step == Step::Corrected)
    for (unsigned int i = 0; i < n; ++i)
      m_predicted[i] = std::abs(m_pz[i]);
}

void Observer::integrate(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("Observer::integrate: dt must be positive, got " + formatNumber(dt));
  if (m_chiHat.size() == 0)
    throw std::logic_error("Observer::integrate called before initialize");
  for (unsigned int r = 0; r < m_sHat.size(); ++r) {
    m_sHat[r] += dt * m_sHatDot[r];
    m_pxi[r] += dt * m_pxiDot[r];
  }
  for (unsigned int i = 0; i < m_chiHat.size(); ++i) {
    m_chiHat[i] += dt * m_chiHatStep[i];
    m_pz[i] += dt * m_pzDot[i];
    m_predicted[i] = std::abs(m_pz[i]);
  }
}

void Observer::copyState(double *dst) const
{
  for (const vpColVector *v : {&m_sHat, &m_chiHat, &m_pxi, &m_pz, &m_sHatDot, &m_chiHatStep, &m_pxiDot, &m_pzDot}) {
    std::copy(v->data, v->data + v->size(), dst);
    dst += v->size();
  }
}

void Observer::setState(const double *src)
{
  for (vpColVector *v : {&m_sHat, &m_chiHat, &m_pxi, &m_pz, &m_sHatDot, &m_chiHatStep, &m_pxiDot, &m_pzDot}) {
    std::copy(src, src + v->size(), v->data);
    src += v->size();
  }
  for (unsigned int i = 0; i < m_pz.size(); ++i)
    m_predicted[i] = std::abs(m_pz[i]);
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
