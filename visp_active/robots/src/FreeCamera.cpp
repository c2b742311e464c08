#include <visp_active/robots/FreeCamera.h>
#include <visp_active/internal/Checks.h>

#include <cmath>
#include <stdexcept>


namespace visp_active
{
FreeCamera::FreeCamera(const vpHomogeneousMatrix &cMo0, double maxTranslationSpeed, double maxRotationSpeed)
  : m_cMo(cMo0)
{
  if (!cMo0.isAnHomogeneousMatrix())
    throw std::invalid_argument("FreeCamera: the initial pose is not a valid homogeneous transformation");
  setAxisBounds(maxTranslationSpeed, maxRotationSpeed);
}

void FreeCamera::setVelocity(const vpColVector &v)
{
  checkTwist(v, "FreeCamera::setVelocity");
  if (stopped())
    return;
  saturateAxes(v, m_velocity);
}

bool FreeCamera::motionLimits(MotionLimits &out) const
{
  out.rates.resize(0, 0);
  out.rateBound.resize(0);
  appendAxisRates(out);
  out.marginRates.resize(0, 0);
  out.margins.resize(0);
  out.bands.resize(0);
  return out.rates.getRows() > 0;
}

void FreeCamera::move(double dt)
{
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("FreeCamera::move: dt must be positive, got " + formatNumber(dt));
  // cMo <- exp(u dt)^-1 cMo with exp the SE(3) exponential of vpExponentialMap::direct, written on
  // cMo's 3x4 block in place (vpExponentialMap builds several heap-allocated matrices per call):
  // with W = [w dt]x and theta = |w dt|, R = I + a W + b W^2 and t = (I + b W + c W^2) v dt.
  const double *u = m_velocity.data;
  const double w[3] = {u[3] * dt, u[4] * dt, u[5] * dt}, v[3] = {u[0] * dt, u[1] * dt, u[2] * dt};
  const double th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2], th = std::sqrt(th2);
  double a, b, c; // sin(th) / th, (1 - cos th) / th^2, (th - sin th) / th^3
  if (th < 1e-2) { // their series, to th^4: below 1e-2 the truncation is under 3e-17 relative
    a = 1 - th2 / 6 * (1 - th2 / 20);
    b = 0.5 - th2 / 24 * (1 - th2 / 30);
    c = 1.0 / 6 - th2 / 120 * (1 - th2 / 42);
  } else {
    a = std::sin(th) / th;
    b = (1 - std::cos(th)) / th2;
    c = (th - std::sin(th)) / (th2 * th);
  }
  const double W[3][3] = {{0, -w[2], w[1]}, {w[2], 0, -w[0]}, {-w[1], w[0], 0}};
  double R[3][3], t[3];
  for (unsigned int i = 0; i < 3; ++i) {
    double Wv = 0, W2v = 0;
    for (unsigned int j = 0; j < 3; ++j) {
      const double W2ij = W[i][0] * W[0][j] + W[i][1] * W[1][j] + W[i][2] * W[2][j];
      R[i][j] = (i == j ? 1.0 : 0.0) + a * W[i][j] + b * W2ij;
      Wv += W[i][j] * v[j];
      W2v += W2ij * v[j];
    }
    t[i] = v[i] + b * Wv + c * W2v;
  }
  // exp^-1 = [R^T, -R^T t]: cMo <- [R^T R_c, R^T (t_c - t)]
  double M[3][4];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j) {
      double sum = 0;
      for (unsigned int k = 0; k < 3; ++k)
        sum += R[k][i] * (m_cMo[k][j] - (j == 3 ? t[k] : 0));
      M[i][j] = sum;
    }
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 4; ++j)
      m_cMo[i][j] = M[i][j];
}
} // namespace visp_active
