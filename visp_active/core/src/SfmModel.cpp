#include <visp_active/core/SfmModel.h>

#include "PointKernels.h"

#include <sstream>
#include <stdexcept>

namespace visp_active
{
unsigned int SfmModel::pointCount(const vpColVector &s)
{
  if (s.size() == 0 || s.size() % 2 != 0) {
    std::ostringstream msg;
    msg << "feature vector s must stack (x, y) per point: got " << s.size() << " entries";
    throw std::invalid_argument(msg.str());
  }
  return s.size() / 2;
}

void SfmModel::checkSizes(const vpColVector &s, const vpColVector *chi, const vpColVector &u, const char *where)
{
  const unsigned int n = pointCount(s);
  if (chi && chi->size() != n) {
    std::ostringstream msg;
    msg << where << ": chi has " << chi->size() << " entries, s has " << n << " points";
    throw std::invalid_argument(msg.str());
  }
  if (u.size() != 6) {
    std::ostringstream msg;
    msg << where << ": twist u must have 6 entries (v, w), got " << u.size();
    throw std::invalid_argument(msg.str());
  }
}

vpColVector SfmModel::fm(const vpColVector &s, const vpColVector &u)
{
  checkSizes(s, nullptr, u, "SfmModel::fm");
  const unsigned int n = s.size() / 2;
  vpColVector out(2 * n);
  for (unsigned int i = 0; i < n; ++i) {
    kernels::fm(s[2 * i], s[2 * i + 1], u.data, out[2 * i], out[2 * i + 1]);
  }
  return out;
}

vpMatrix SfmModel::omega(const vpColVector &s, const vpColVector &u)
{
  checkSizes(s, nullptr, u, "SfmModel::omega");
  const unsigned int n = s.size() / 2;
  vpMatrix out(n, 2 * n, 0.0);
  for (unsigned int i = 0; i < n; ++i) {
    kernels::omega(s[2 * i], s[2 * i + 1], u.data, out[i][2 * i], out[i][2 * i + 1]);
  }
  return out;
}

vpColVector SfmModel::fu(const vpColVector &s, const vpColVector &chi, const vpColVector &u)
{
  checkSizes(s, &chi, u, "SfmModel::fu");
  const unsigned int n = chi.size();
  vpColVector out(n);
  for (unsigned int i = 0; i < n; ++i)
    out[i] = kernels::fu(s[2 * i], s[2 * i + 1], chi[i], u.data);
  return out;
}

vpColVector SfmModel::sDot(const vpColVector &s, const vpColVector &chi, const vpColVector &u)
{
  checkSizes(s, &chi, u, "SfmModel::sDot");
  vpColVector out = fm(s, u);
  for (unsigned int i = 0; i < chi.size(); ++i) {
    double ox, oy;
    kernels::omega(s[2 * i], s[2 * i + 1], u.data, ox, oy);
    out[2 * i] += ox * chi[i];
    out[2 * i + 1] += oy * chi[i];
  }
  return out;
}

vpColVector SfmModel::sigmaSquared(const vpColVector &s, const vpColVector &u)
{
  checkSizes(s, nullptr, u, "SfmModel::sigmaSquared");
  const unsigned int n = s.size() / 2;
  vpColVector out(n);
  for (unsigned int i = 0; i < n; ++i) {
    double ox, oy;
    kernels::omega(s[2 * i], s[2 * i + 1], u.data, ox, oy);
    out[i] = ox * ox + oy * oy;
  }
  return out;
}

double SfmModel::meanSigmaSquared(const vpColVector &s, const vpColVector &u)
{
  checkSizes(s, nullptr, u, "SfmModel::meanSigmaSquared");
  return kernels::meanSigmaSquared(s.data, s.size() / 2, u.data, nullptr);
}

vpColVector SfmModel::meanSigmaSquaredGradient(const vpColVector &s, const vpColVector &u)
{
  checkSizes(s, nullptr, u, "SfmModel::meanSigmaSquaredGradient");
  vpColVector grad(6);
  kernels::meanSigmaSquared(s.data, s.size() / 2, u.data, grad.data);
  return grad;
}
} // namespace visp_active
