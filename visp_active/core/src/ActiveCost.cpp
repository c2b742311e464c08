#include <visp_active/core/ActiveCost.h>
#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/core/SfmModel.h>

#include "PointKernels.h"

#include <visp_active/internal/Checks.h>

#include <cmath>
#include <stdexcept>

namespace visp_active
{
namespace
{
// Below this speed (m/s) the camera is still starting from rest: the ratio says nothing yet.
constexpr double kMovingSpeed = 0.01;
} // namespace

ActiveCost::ActiveCost(double k, double kSigma, double gamma, double kD, double kE)
  : m_k(k), m_kSigma(kSigma), m_gamma(gamma), m_kD(kD), m_kE(kE)
{
  if (!(kE >= 0) || !std::isfinite(kE))
    throw std::invalid_argument("ActiveCost: kE must be >= 0 (0: no swirl penalty), got " + formatNumber(kE));
  requirePositive(k, "ActiveCost: k");
  requirePositive(kSigma, "ActiveCost: kSigma");
  requirePositive(gamma, "ActiveCost: gamma");
  requirePositive(kD, "ActiveCost: kD");
}

double ActiveCost::value(const vpColVector &s, const vpColVector &u) const
{
  const double sigma2 = SfmModel::meanSigmaSquared(s, u);
  return m_kSigma * m_gamma * std::log((m_gamma + sigma2) / m_gamma) - 0.5 * m_kD * u.sumSquare();
}

double ActiveCost::excitationGradient(const vpColVector &s, const vpColVector &u, double *grad) const
{
  const double sigma2 = kernels::meanSigmaSquared(s.data, s.size() / 2, u.data, grad);
  const double weight = m_kSigma * m_gamma / (m_gamma + sigma2);
  for (unsigned int k = 0; k < 6; ++k)
    grad[k] *= weight;
  return sigma2;
}

vpColVector ActiveCost::gradient(const vpColVector &s, const vpColVector &u) const
{
  vpColVector out;
  gradient(s, u, out);
  return out;
}

void ActiveCost::gradient(const vpColVector &s, const vpColVector &u, vpColVector &out) const
{
  SfmModel::checkSizes(s, nullptr, u, "ActiveCost::gradient");
  double grad[6];
  excitationGradient(s, u, grad);
  out.resize(6, false);
  for (unsigned int k = 0; k < 6; ++k)
    out[k] = grad[k] - u[k] * m_kD;
}

vpColVector ActiveCost::term(const vpColVector &s, const vpColVector &u, bool active) const
{
  vpColVector out;
  term(s, u, active, out);
  return out;
}

void ActiveCost::term(const vpColVector &s, const vpColVector &u, bool active, vpColVector &out) const
{
  if (active) {
    gradient(s, u, out);
    out *= m_k;
    return;
  }
  SfmModel::checkSizes(s, nullptr, u, "ActiveCost::term");
  out.resize(6, false);
  for (unsigned int k = 0; k < 6; ++k)
    out[k] = u[k] * (-m_k * m_kD);
}

void ActiveCost::addSwirlPenalty(const vpColVector &e, const vpColVector &eDot, const vpMatrix &L,
                                 vpColVector &r) const
{
  if (m_kE == 0)
    return;
  const unsigned int m = e.size();
  if (eDot.size() != m || L.getRows() != m || L.getCols() != 6 || r.size() != 6)
    throw std::invalid_argument("ActiveCost::addSwirlPenalty: e and e' need 2N entries, L 2N x 6 and r 6");
  double nu2 = 0, along = 0;
  for (unsigned int i = 0; i < m; ++i) {
    nu2 += e[i] * e[i];
    along += e[i] * eDot[i];
  }
  if (!(nu2 > 0))
    return;
  const double c = along / nu2, gain = -m_k * m_kE / nu2;
  for (unsigned int i = 0; i < m; ++i) { // r += gain L^T e_perp, row by row
    const double ePerp = eDot[i] - c * e[i];
    for (unsigned int k = 0; k < 6; ++k)
      r[k] += gain * L[i][k] * ePerp;
  }
}

double ActiveCost::ascentRatio(const vpColVector &s, const vpColVector &u, const vpMatrix &P) const
{
  SfmModel::checkSizes(s, nullptr, u, "ActiveCost::ascentRatio");
  if (P.getRows() != 6 || P.getCols() != 6)
    throw std::invalid_argument("ActiveCost::ascentRatio: the projector must be 6x6");
  const double speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (speed < kMovingSpeed)
    return INFINITY; // starting from rest the main task moves the camera first; the gradient follows it
  double grad[6];
  excitationGradient(s, u, grad);
  double projected = 0; // |P grad|^2
  for (unsigned int i = 0; i < 6; ++i) {
    double Pg = 0;
    for (unsigned int k = 0; k < 6; ++k)
      Pg += P[i][k] * grad[k];
    projected += Pg * Pg;
  }
  return std::sqrt(projected) / (m_kSigma * speed);
}

vpColVector ActiveCost::seedDirection(const vpColVector &s, const vpColVector &u, const vpMatrix &P) const
{
  SfmModel::checkSizes(s, nullptr, u, "ActiveCost::seedDirection");
  if (P.getRows() != 6 || P.getCols() != 6)
    throw std::invalid_argument("ActiveCost::seedDirection: the projector must be 6x6");
  const double speed = u.frobeniusNorm();
  // sigma^2 = v^T Q v, Q the mean of [[1, 0, -x], [0, 1, -y], [-x, -y, x^2 + y^2]] over the points
  const unsigned int n = s.size() / 2;
  vpMatrix H(6, 6, 0.0);
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1];
    H[0][0] += 1;
    H[1][1] += 1;
    H[0][2] -= x;
    H[1][2] -= y;
    H[2][2] += x * x + y * y;
  }
  H[2][0] = H[0][2];
  H[2][1] = H[1][2];
  H /= n;
  requireUsable(P, "ActiveCost::seedDirection: P");
  guardLinearAlgebra();
  vpMatrix M = P * H * P;
  M = (M + M.t()) * 0.5; // symmetric to the last bit, as LAPACK's dsyev (and ViSP's check) require
  vpColVector values;
  vpMatrix vectors;
  M.eigenValues(values, vectors); // symmetric: LAPACK's dsyev
  const double top = values.getMaxValue();
  // d: the unit direction of the top eigenspace nearest the current twist (the eigenspace is a
  // plane by symmetry at the poses that need the seed, so the pick must not jump from step to step)
  vpColVector d(6, 0.0), fallback;
  for (unsigned int j = 0; j < values.size(); ++j)
    if (values[j] >= 0.9 * top) {
      const vpColVector c = vectors.getCol(j);
      d += c * (c * u);
      if (fallback.size() == 0)
        fallback = c;
    }
  const double norm = d.frobeniusNorm();
  if (norm > 1e-12 * speed)
    d /= norm;
  else
    d = fallback[0] + fallback[1] + fallback[2] < 0 ? -fallback : fallback; // a fixed orientation
  return d;
}
} // namespace visp_active
