#include <gtest/gtest.h>

#include <visp_active/ActiveCost.h>

#include "TrueMotion.h"

using namespace visp_active;
using namespace visp_active_test;

TEST(ActiveCost, GradientMatchesFiniteDifferencesOfTheValue)
{
  const ActiveCost cost(1, 10, 1, 4);
  for (unsigned int seed = 1; seed < 6; ++seed) {
    Scene scene(4, seed);
    const vpColVector s = scene.s(), g = cost.gradient(s, scene.u);
    const double h = 1e-6;
    for (unsigned int j = 0; j < 6; ++j) {
      vpColVector up = scene.u, um = scene.u;
      up[j] += h;
      um[j] -= h;
      // central difference: O(h^2 V''') ~ 1e-11 truncation, eps |V| / h ~ 1e-9 rounding
      EXPECT_NEAR(g[j], (cost.value(s, up) - cost.value(s, um)) / (2 * h), 1e-7) << "seed " << seed << " j " << j;
    }
  }
}

TEST(ActiveCost, TermIsKTimesGradientOrPureDamping)
{
  const ActiveCost cost(2, 10, 1, 4);
  Scene scene(4, 9);
  const vpColVector s = scene.s();
  const vpColVector on = cost.term(s, scene.u, true), off = cost.term(s, scene.u, false), g = cost.gradient(s, scene.u);
  for (unsigned int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(on[j], 2 * g[j]);
    EXPECT_DOUBLE_EQ(off[j], -2 * 4 * scene.u[j]);
  }
}

TEST(ActiveCost, RejectsNonPositiveGains)
{
  EXPECT_THROW(ActiveCost(0, 10, 1, 4), std::invalid_argument);
  EXPECT_THROW(ActiveCost(1, 10, -1, 4), std::invalid_argument);
  EXPECT_THROW(ActiveCost(1, 10, 1, 0), std::invalid_argument);
}
