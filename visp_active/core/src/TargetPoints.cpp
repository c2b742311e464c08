#include <visp_active/internal/TargetPoints.h>

#include <cmath>

namespace visp_active
{
vpMatrix squareCorners(double size)
{
  const double h = 0.5 * size;
  const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  vpMatrix P(4, 3, 0.0);
  for (unsigned int k = 0; k < 4; ++k) {
    P[k][0] = corners[k][0];
    P[k][1] = corners[k][1];
  }
  return P;
}

int projectPoints(const vpMatrix &points, const vpHomogeneousMatrix &M, vpColVector &s, vpColVector &chi)
{
  const unsigned int n = points.getRows();
  s.resize(2 * n, false);
  chi.resize(n, false);
  for (unsigned int i = 0; i < n; ++i) {
    const double *p = points[i];
    double c[3];
    for (unsigned int r = 0; r < 3; ++r)
      c[r] = M[r][0] * p[0] + M[r][1] * p[1] + M[r][2] * p[2] + M[r][3];
    if (!(c[2] > 0))
      return static_cast<int>(i);
    chi[i] = 1 / c[2];
    s[2 * i] = c[0] * chi[i];
    s[2 * i + 1] = c[1] * chi[i];
  }
  return -1;
}

double squareSide(const vpMatrix &points)
{
  const double size = points.getRows() == 4 && points.getCols() == 3 ? 2 * points[1][0] : 0;
  if (!(size > 0))
    return 0;
  const vpMatrix expected = squareCorners(size);
  for (unsigned int i = 0; i < points.size(); ++i)
    if (!(std::abs(points.data[i] - expected.data[i]) < 1e-9)) // 1e-9 m: the TOML's decimals, not a tolerance of the method
      return 0;
  return size;
}
} // namespace visp_active
