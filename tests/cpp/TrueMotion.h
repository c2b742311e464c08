// Ground truth for the tests: exact projection of points seen by a camera moving with a twist,
// and central finite differences along that motion.
#pragma once

#include <functional>
#include <random>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/simulation/Scenario.h>

namespace visp_active_test
{
/*! A random scene: N points about 0.4 to 1.2 m in front of the camera, and a random twist. */
struct Scene {
  visp_active::Scenario scenario; // only points and cMo are used
  vpColVector u;

  Scene(unsigned int n, unsigned int seed, double speed = 0.5)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-1, 1);
    scenario.points.resize(n, 3);
    for (unsigned int i = 0; i < n; ++i) {
      scenario.points[i][0] = 0.3 * uni(rng);
      scenario.points[i][1] = 0.3 * uni(rng);
      scenario.points[i][2] = 0.8 + 0.4 * uni(rng); // camera frame = object frame at cMo = I
    }
    scenario.cMo.eye();
    u.resize(6);
    for (unsigned int j = 0; j < 6; ++j)
      u[j] = speed * uni(rng);
  }

  /*! Pose after moving with the constant twist u for time h (h may be negative). */
  vpHomogeneousMatrix poseAt(double h) const { return vpExponentialMap::direct(u, h).inverse() * scenario.cMo; }

  void featuresAt(double h, vpColVector &s, vpColVector &chi) const { scenario.project(poseAt(h), s, chi); }
  vpColVector s(double h = 0) const
  {
    vpColVector s_, chi_;
    featuresAt(h, s_, chi_);
    return s_;
  }
  vpColVector chi(double h = 0) const
  {
    vpColVector s_, chi_;
    featuresAt(h, s_, chi_);
    return chi_;
  }
};

/*! Central difference (f(h) - f(-h)) / 2h of a matrix-valued function of time. */
inline vpMatrix centralDifference(const std::function<vpMatrix(double)> &f, double h)
{
  return (f(h) - f(-h)) / (2 * h);
}

/*! Largest absolute entry of A - B. */
inline double maxAbsDiff(const vpMatrix &A, const vpMatrix &B)
{
  const vpMatrix D = A - B;
  double m = 0;
  for (unsigned int i = 0; i < D.size(); ++i)
    m = std::max(m, std::abs(D.data[i]));
  return m;
}

inline vpMatrix asColumn(const vpColVector &v) { return vpMatrix(v); }

// Central differences with step h = 1e-5 s on motions with |u| <= 1 and |x|, |y| <= 0.5: the truncation
// error is h^2/6 |f'''| ~ 1e-10 and the rounding error eps |f| / h ~ 1e-11, so 1e-7 flags any wrong term
// (a wrong term is O(|u|) ~ 0.1) while never flagging a right one.
constexpr double kFdStep = 1e-5;
constexpr double kFdTol = 1e-7;
} // namespace visp_active_test
