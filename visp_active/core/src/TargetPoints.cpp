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
