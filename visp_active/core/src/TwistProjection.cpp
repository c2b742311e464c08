#include <visp_active/internal/Checks.h>
#include <visp_active/core/TwistProjection.h>

#include "SmallLinearAlgebra.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace visp_active
{
namespace
{
double dot6(const double *a, const double *x)
{
  return a[0] * x[0] + a[1] * x[1] + a[2] * x[2] + a[3] * x[3] + a[4] * x[4] + a[5] * x[5];
}

// a^T x <= c within tol relative to max(1, |c|)
bool kept(const double *a, double c, const double *x, double tol)
{
  return dot6(a, x) <= c + tol * std::max(1.0, std::abs(c));
}
} // namespace

void TwistProjection::clearBounds() { m_count = 0; }

void TwistProjection::addBound(const double *a, double c)
{
  requireFinite(a, 6, "TwistProjection::addBound: a bound's row");
  requireFinite(&c, 1, "TwistProjection::addBound: a bound's limit");
  if (m_C.getRows() <= m_count) { // grows to the most rows a servo uses, then stays
    const unsigned int rows = std::max(16u, 2 * m_count);
    m_C.resize(rows, 6, false);
    m_c.resize(rows, false);
  }
  std::copy(a, a + 6, m_C[m_count]);
  m_c[m_count] = c;
  ++m_count;
}

vpMatrix TwistProjection::boundRows() const
{
  vpMatrix C(m_count, 6);
  std::copy(m_C.data, m_C.data + 6 * m_count, C.data);
  return C;
}

vpColVector TwistProjection::boundLimits() const
{
  vpColVector c(m_count);
  std::copy(m_c.data, m_c.data + m_count, c.data);
  return c;
}

bool TwistProjection::satisfied(const double *x) const
{
  for (unsigned int i = 0; i < m_count; ++i)
    if (!kept(m_C[i], m_c[i], x, kTolerance))
      return false;
  return true;
}

double TwistProjection::largestStep(const double *from, const double *dir, double cap) const
{
  if (!(cap >= 0))
    throw std::invalid_argument("TwistProjection::largestStep: cap must be >= 0, got " + formatNumber(cap));
  double step = cap;
  for (unsigned int i = 0; i < m_count; ++i) {
    const double rate = dot6(m_C[i], dir);
    if (rate > 0)
      step = std::min(step, std::max(0.0, m_c[i] - dot6(m_C[i], from)) / rate);
  }
  return step;
}

void TwistProjection::setWeights(const double *w)
{
  for (unsigned int k = 0; k < 6; ++k) {
    if (!(w[k] > 0) || !std::isfinite(w[k]))
      throw std::invalid_argument("TwistProjection::setWeights: the weights must be positive, got " +
                                  formatNumber(w[k]));
    m_weights[k] = w[k];
  }
}

bool TwistProjection::step(const double *g, double *p, double *multipliers) const
{
  // The equality-constrained step of the active-set method in the weighted metric W: with the
  // working rows A (the main task's, then the working bounds'), p = -W^-1 (g + A^T l) and
  // A p = 0, so (A W^-1 A^T) l = -A W^-1 g. A's rows are independent: a bound joins only when it
  // blocks a step that the other rows leave free.
  const unsigned int k = m_mainCount + m_workingCount;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> S(k, k);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> b(k);
  auto rowOf = [&](unsigned int i) { return i < m_mainCount ? m_M[i] : m_C[m_working[i - m_mainCount]]; };
  for (unsigned int i = 0; i < k; ++i) {
    const double *ai = rowOf(i);
    double bi = 0;
    for (unsigned int c = 0; c < 6; ++c)
      bi -= ai[c] * g[c] / m_weights[c];
    b[i] = bi;
    for (unsigned int j = 0; j <= i; ++j) {
      const double *aj = rowOf(j);
      double sij = 0;
      for (unsigned int c = 0; c < 6; ++c)
        sij += ai[c] * aj[c] / m_weights[c];
      S(i, j) = S(j, i) = sij;
    }
  }
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> l(k);
  if (k > 0) {
    const Eigen::LDLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> ldlt(S);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() >= detail::kMinReciprocalCondition))
      return false;
    l = ldlt.solve(b);
  }
  for (unsigned int c = 0; c < 6; ++c) {
    double sum = g[c];
    for (unsigned int i = 0; i < k; ++i)
      sum += rowOf(i)[c] * l[i];
    p[c] = -sum / m_weights[c];
  }
  for (unsigned int i = m_mainCount; i < k; ++i)
    multipliers[i - m_mainCount] = l[i];
  return true;
}

TwistProjection::Outcome TwistProjection::project(const vpMatrix &main, const vpColVector &desired,
                                                  const vpColVector &feasible, vpColVector &x)
{
  if (desired.size() != 6 || feasible.size() != 6 || (main.getRows() > 0 && main.getCols() != 6) ||
      main.getRows() >= 6)
    throw std::invalid_argument("TwistProjection::project: twists have 6 entries and the main task at most 5 rows of 6");
  requireFinite(main.data, main.size(), "TwistProjection::project: the main task");
  requireFinite(desired.data, 6, "TwistProjection::project: the desired twist");
  requireFinite(feasible.data, 6, "TwistProjection::project: the feasible twist");
  if (satisfied(desired.data)) {
    x = desired;
    m_workingCount = 0;
    return Outcome::Inside;
  }
  if (!satisfied(feasible.data)) { // the method keeps every bound only from a point that does
    m_workingCount = 0;
    return Outcome::Failed;
  }
  ++m_solverCalls;
  // The primal active-set method (Nocedal and Wright, Numerical Optimization, Algorithm 16.3) from
  // the feasible point: each step keeps every bound, so an answer cut short is still within them.
  m_mainCount = main.getRows();
  m_M.resize(m_mainCount, 6, false);
  std::copy(main.data, main.data + 6 * m_mainCount, m_M.data);
  double y[6], g[6], p[6], multipliers[6];
  std::copy(feasible.data, feasible.data + 6, y);
  // the bounds kept as equalities at the start: those of the previous answer that bind here too
  const unsigned int previous = m_workingCount;
  m_workingCount = 0;
  for (unsigned int w = 0; w < previous; ++w) {
    const unsigned int i = m_working[w];
    if (i < m_count && m_workingCount + m_mainCount < 6 &&
        std::abs(dot6(m_C[i], y) - m_c[i]) <= kTolerance * std::max(1.0, std::abs(m_c[i])))
      m_working[m_workingCount++] = i;
  }
  for (unsigned int iteration = 0; iteration < kMaxIterations; ++iteration) {
    for (unsigned int c = 0; c < 6; ++c)
      g[c] = m_weights[c] * (y[c] - desired[c]);
    if (!step(g, p, multipliers))
      break;
    double size = 0;
    for (unsigned int c = 0; c < 6; ++c)
      size = std::max(size, std::abs(p[c]) * std::sqrt(m_weights[c]));
    if (size <= kTolerance * (1 + std::sqrt(dot6(y, y)))) {
      // at the working set's optimum: done unless a working bound pulls inwards (multiplier < 0)
      unsigned int drop = m_workingCount;
      double most = -kTolerance;
      for (unsigned int w = 0; w < m_workingCount; ++w)
        if (multipliers[w] < most) {
          most = multipliers[w];
          drop = w;
        }
      if (drop == m_workingCount) {
        x.resize(6, false);
        std::copy(y, y + 6, x.data);
        return Outcome::Solved;
      }
      std::copy(m_working + drop + 1, m_working + m_workingCount, m_working + drop);
      --m_workingCount;
      continue;
    }
    // the longest part of the step that keeps every bound; the first bound it meets joins
    double alpha = 1;
    unsigned int blocking = m_count;
    for (unsigned int i = 0; i < m_count; ++i) {
      if (std::find(m_working, m_working + m_workingCount, i) != m_working + m_workingCount)
        continue;
      const double rate = dot6(m_C[i], p);
      if (rate > 0) {
        const double room = std::max(0.0, m_c[i] - dot6(m_C[i], y)) / rate;
        if (room < alpha) {
          alpha = room;
          blocking = i;
        }
      }
    }
    for (unsigned int c = 0; c < 6; ++c)
      y[c] += alpha * p[c];
    if (blocking < m_count) {
      if (m_workingCount + m_mainCount >= 6)
        break; // a vertex already: a step there is a rounding error
      m_working[m_workingCount++] = blocking;
    }
  }
  m_workingCount = 0;
  return Outcome::Failed;
}
} // namespace visp_active
