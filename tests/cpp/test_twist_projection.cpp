#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <visp3/core/vpQuadProg.h>

#include <visp_active/core/TwistProjection.h>

using namespace visp_active;

namespace
{
double dot6(const double *a, const double *b)
{
  double s = 0;
  for (unsigned int k = 0; k < 6; ++k)
    s += a[k] * b[k];
  return s;
}

/*! A random problem: main rows, bounds around a feasible twist (each bound's slack at it random,
    some zero: binding there), and a desired twist that breaks several of them. */
struct Problem {
  vpMatrix M;
  vpColVector desired, feasible;
  TwistProjection projection;
  vpMatrix C;
  vpColVector c;

  Problem(unsigned int seed, unsigned int mainRows, unsigned int bounds)
    : M(mainRows, 6), desired(6), feasible(6), C(bounds, 6), c(bounds)
  {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> slack(0, 0.5);
    for (unsigned int i = 0; i < mainRows; ++i)
      for (unsigned int k = 0; k < 6; ++k)
        M[i][k] = n(rng);
    for (unsigned int k = 0; k < 6; ++k)
      feasible[k] = 0.3 * n(rng);
    desired = feasible;
    vpColVector step(6);
    for (unsigned int k = 0; k < 6; ++k)
      step[k] = n(rng);
    // the desired twist: the feasible one moved within M's null space (so M desired = M feasible)
    if (mainRows > 0) {
      vpMatrix P;
      P.eye(6);
      P -= M.pseudoInverse() * M;
      step = P * step;
    }
    desired += 2.0 * step;
    for (unsigned int i = 0; i < bounds; ++i) {
      for (unsigned int k = 0; k < 6; ++k)
        C[i][k] = n(rng);
      c[i] = dot6(C[i], feasible.data) + (i % 4 == 0 ? 0.0 : slack(rng));
      projection.addBound(C[i], c[i]);
    }
  }
};
} // namespace

TEST(TwistProjection, ADesiredTwistWithinTheBoundsIsTheAnswer)
{
  TwistProjection p;
  const double a[6] = {1, 0, 0, 0, 0, 0};
  p.addBound(a, 0.5);
  vpColVector desired(6, 0.1), x(6, 0.0);
  EXPECT_EQ(p.project(vpMatrix(0, 6), desired, vpColVector(6, 0.0), x), TwistProjection::Outcome::Inside);
  EXPECT_EQ(x, desired);
  EXPECT_EQ(p.solverCalls(), 0u) << "nothing solved";
}

TEST(TwistProjection, OneBoundIsTheClosedFormOfTheWeightedProjection)
{
  // One halfspace a^T x <= c: x = x_d - l W^-1 a with l = (a^T x_d - c) / (a^T W^-1 a).
  TwistProjection p;
  const double a[6] = {1, 2, 0, 0, -1, 0.5}, w[6] = {100, 100, 1, 1, 1, 1};
  p.addBound(a, 0.2);
  p.setWeights(w);
  vpColVector desired(6), x(6);
  for (unsigned int k = 0; k < 6; ++k)
    desired[k] = 0.3 * (k + 1);
  ASSERT_EQ(p.project(vpMatrix(0, 6), desired, vpColVector(6, 0.0), x), TwistProjection::Outcome::Solved);
  double aWa = 0;
  for (unsigned int k = 0; k < 6; ++k)
    aWa += a[k] * a[k] / w[k];
  const double l = (dot6(a, desired.data) - 0.2) / aWa;
  for (unsigned int k = 0; k < 6; ++k) // the tolerance: the rounding of the 1x1 and 6x6 solves
    EXPECT_NEAR(x[k], desired[k] - l * a[k] / w[k], 1e-12) << k;
}

class TwistProjectionProblems : public ::testing::TestWithParam<unsigned int>
{
};

namespace
{
/*! The optimum by brute force: the equality-constrained minimum for every set of at most 6 - k
    bounds held as equalities (with the main rows), the least cost among those within every bound.
    The optimum of the convex programme is one of them. */
double bruteForceCost(const Problem &pb, const double *w)
{
  const unsigned int k = pb.M.getRows(), p = pb.C.getRows();
  double best = INFINITY;
  for (unsigned int set = 0; set < (1u << p); ++set) {
    unsigned int count = 0;
    for (unsigned int i = 0; i < p; ++i)
      count += (set >> i) & 1;
    if (count + k > 6)
      continue;
    vpMatrix A(k + count, 6);
    vpColVector b(k + count);
    for (unsigned int i = 0; i < k; ++i) {
      for (unsigned int c = 0; c < 6; ++c)
        A[i][c] = pb.M[i][c];
      b[i] = dot6(pb.M[i], pb.desired.data);
    }
    for (unsigned int i = 0, r = k; i < p; ++i)
      if ((set >> i) & 1) {
        for (unsigned int c = 0; c < 6; ++c)
          A[r][c] = pb.C[i][c];
        b[r++] = pb.c[i];
      }
    vpColVector x = pb.desired;
    if (A.getRows()) { // x = x_d - W^-1 A^T (A W^-1 A^T)^-1 (A x_d - b)
      vpMatrix AW = A;
      for (unsigned int r = 0; r < A.getRows(); ++r)
        for (unsigned int c = 0; c < 6; ++c)
          AW[r][c] /= w[c];
      const vpMatrix S = AW * A.t();
      if (std::abs(S.det()) < 1e-12)
        continue;
      x -= AW.t() * (S.inverseByLU() * (A * pb.desired - b));
    }
    bool within = true;
    for (unsigned int i = 0; i < p && within; ++i)
      within = dot6(pb.C[i], x.data) <= pb.c[i] + 1e-9;
    if (!within)
      continue;
    double cost = 0;
    for (unsigned int c = 0; c < 6; ++c)
      cost += w[c] * (x[c] - pb.desired[c]) * (x[c] - pb.desired[c]);
    best = std::min(best, cost);
  }
  return best;
}
} // namespace

TEST_P(TwistProjectionProblems, TheAnswerIsTheOptimumAndNeverWorseThanViSPs)
{
  // The answer keeps every bound and the main task (to the rounding of 6 x 6 solves on values of
  // order 1: 1e-9) and its cost is the optimum's, found by brute force over the sets of binding
  // bounds (the same rounding). Against ViSP's own solver of the same programme,
  // vpQuadProg::solveQP (min |Q x - r|^2 with Q = W^1/2, r = W^1/2 x_d): never a larger cost;
  // vpQuadProg stops short of the optimum on some of these problems (3 of the 120: seeds 11, 14
  // and 20 without a main task, 1 % to 6 % above the optimum's cost).
  const unsigned int seed = GetParam();
  for (unsigned int mainRows : {0u, 1u, 4u}) {
    Problem pb(seed * 7 + mainRows, mainRows, 10);
    const double w[6] = {100, 100, 1, 1, 1, 1};
    pb.projection.setWeights(w);
    vpColVector x(6);
    const TwistProjection::Outcome outcome = pb.projection.project(pb.M, pb.desired, pb.feasible, x);
    ASSERT_NE(outcome, TwistProjection::Outcome::Failed) << "seed " << seed << ", main rows " << mainRows;
    for (unsigned int i = 0; i < pb.C.getRows(); ++i)
      EXPECT_LE(dot6(pb.C[i], x.data), pb.c[i] + 1e-9) << "bound " << i;
    for (unsigned int i = 0; i < mainRows; ++i)
      EXPECT_NEAR(dot6(pb.M[i], x.data), dot6(pb.M[i], pb.desired.data), 1e-9) << "main row " << i;
    double ours = 0;
    for (unsigned int k = 0; k < 6; ++k)
      ours += w[k] * (x[k] - pb.desired[k]) * (x[k] - pb.desired[k]);
    const double optimum = bruteForceCost(pb, w);
    EXPECT_NEAR(ours, optimum, 1e-9 * (1 + optimum)) << "seed " << seed << ", main rows " << mainRows;
    vpMatrix Q(6, 6, 0.0);
    for (unsigned int k = 0; k < 6; ++k)
      Q[k][k] = std::sqrt(w[k]);
    const vpColVector r = Q * pb.desired;
    vpColVector b(mainRows), reference(6);
    for (unsigned int i = 0; i < mainRows; ++i)
      b[i] = dot6(pb.M[i], pb.desired.data);
    vpQuadProg qp;
    const bool solved = mainRows ? qp.solveQP(Q, r, pb.M, b, pb.C, pb.c, reference)
                                 : qp.solveQPi(Q, r, pb.C, pb.c, reference);
    if (!solved)
      continue; // vpQuadProg found no start: nothing to compare with (ours starts from the feasible twist)
    double theirs = 0;
    for (unsigned int k = 0; k < 6; ++k)
      theirs += w[k] * (reference[k] - pb.desired[k]) * (reference[k] - pb.desired[k]);
    EXPECT_LE(ours, theirs * (1 + 1e-9) + 1e-12) << "seed " << seed << ", main rows " << mainRows;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, TwistProjectionProblems, ::testing::Range(1u, 41u));

TEST(TwistProjection, LargestStepIsWhereTheFirstBoundBinds)
{
  TwistProjection p;
  const double a[6] = {1, 0, 0, 0, 0, 0}, b[6] = {0, -1, 0, 0, 0, 0};
  p.addBound(a, 0.5);
  p.addBound(b, 0.1);
  const double from[6] = {0.1, 0, 0, 0, 0, 0}, dir[6] = {1, -1, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(p.largestStep(from, dir, 10), 0.1) << "the second bound: -y <= 0.1";
  EXPECT_DOUBLE_EQ(p.largestStep(from, dir, 0.05), 0.05) << "the cap";
  const double away[6] = {-1, 0, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(p.largestStep(from, away, 3), 3) << "no bound ahead";
}

TEST(TwistProjection, RefusesWhatItCannotUse)
{
  TwistProjection p;
  const double w[6] = {1, 1, 0, 1, 1, 1};
  EXPECT_THROW(p.setWeights(w), std::invalid_argument);
  vpColVector x(6);
  EXPECT_THROW(p.project(vpMatrix(6, 6), vpColVector(6), vpColVector(6), x), std::invalid_argument)
      << "a main task of 6 rows leaves nothing to project";
  EXPECT_THROW(p.project(vpMatrix(0, 6), vpColVector(5), vpColVector(6), x), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const double row[6] = {1, 0, 0, 0, 0, 0}, badRow[6] = {1, 0, nan, 0, 0, 0};
  EXPECT_THROW(p.addBound(badRow, 1), std::invalid_argument);
  EXPECT_THROW(p.addBound(row, inf), std::invalid_argument);
  EXPECT_EQ(p.boundCount(), 0u) << "a refused bound is not added";
  EXPECT_THROW(p.largestStep(row, row, nan), std::invalid_argument);
  vpColVector desired(6, 0.0);
  desired[2] = nan;
  EXPECT_THROW(p.project(vpMatrix(0, 6), desired, vpColVector(6, 0.0), x), std::invalid_argument);
}

TEST(TwistProjection, AFeasibleStartOutsideTheBoundsFailsAndLeavesTheTwist)
{
  // the active-set method keeps every bound only from a point that keeps them
  TwistProjection p;
  const double row[6] = {1, 0, 0, 0, 0, 0};
  p.addBound(row, 0.1);
  vpColVector desired(6, 0.0), outside(6, 0.0), x(6, 7.0);
  desired[0] = outside[0] = 0.5;
  EXPECT_EQ(p.project(vpMatrix(0, 6), desired, outside, x), TwistProjection::Outcome::Failed);
  EXPECT_EQ(x, vpColVector(6, 7.0));
}
