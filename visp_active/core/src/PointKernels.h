// Per-point terms of eq. (1), shared by SfmModel, Observer and the laws so that each formula is
// written once and the hot loop works on plain doubles.
#pragma once

namespace visp_active
{
namespace kernels
{
/*! f_m(s_i, w) of eq. (1); u points at the twist (v, w). */
inline void fm(double x, double y, const double *u, double &fx, double &fy)
{
  fx = x * y * u[3] - (1 + x * x) * u[4] + y * u[5];
  fy = (1 + y * y) * u[3] - x * y * u[4] - x * u[5];
}

/*! Omega_i(s_i, v) = [x v_z - v_x, y v_z - v_y] of eq. (1). */
inline void omega(double x, double y, const double *u, double &ox, double &oy)
{
  ox = x * u[2] - u[0];
  oy = y * u[2] - u[1];
}

/*! f_u(s_i, chi_i, u) = v_z chi^2 + (y w_x - x w_y) chi of eq. (1). */
inline double fu(double x, double y, double chi, const double *u)
{
  return u[2] * chi * chi + (y * u[3] - x * u[4]) * chi;
}
/*! sigma^2 = (1/N) sum_i |Omega_i(s_i, v)|^2 over the n points of s (2n), and into \p grad (6,
    when given) its gradient in u = (v, w), zero in w. */
inline double meanSigmaSquared(const double *s, unsigned int n, const double *u, double *grad)
{
  double sum = 0;
  if (grad)
    for (unsigned int k = 0; k < 6; ++k)
      grad[k] = 0;
  for (unsigned int i = 0; i < n; ++i) {
    const double x = s[2 * i], y = s[2 * i + 1];
    double ox, oy;
    omega(x, y, u, ox, oy);
    sum += ox * ox + oy * oy;
    if (grad) { // d(ox^2 + oy^2)/dv = 2 (-ox, -oy, x ox + y oy)
      grad[0] -= 2 * ox;
      grad[1] -= 2 * oy;
      grad[2] += 2 * (x * ox + y * oy);
    }
  }
  if (grad)
    for (unsigned int k = 0; k < 6; ++k)
      grad[k] /= n;
  return sum / n;
}
} // namespace kernels
} // namespace visp_active
