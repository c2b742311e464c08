/*!
  \file TwistProjection.h
  \brief The twist nearest a desired one that keeps the main task and stays within the robot's bounds.
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*!
  \class TwistProjection
  \brief One small quadratic programme per control period (ours):

  \f[ \mathbf{x} = \arg\min (\mathbf{x} - \mathbf{x}_d)^T\mathbf{W}(\mathbf{x} - \mathbf{x}_d) \quad\text{s.t.}\quad
      \mathbf{M}\mathbf{x} = \mathbf{M}\mathbf{x}_d, \qquad \mathbf{C}\mathbf{x} \le \mathbf{c} \f]

  x is the twist commanded for the coming period, \f$ \mathbf{x}_d \f$ the one the law asks for, the
  rows of M the main task (\f$ \mathbf{J}_\nu \f$ of the norm law (4), or the dominant directions of
  L that law (3) regulates while the weakest are freed): the main task is a constraint, so the
  secondary motion gives way first, and only where the bounds let it; the rows of C are the
  robot's bounds (addBound()), W a diagonal of positive weights (setWeights(); I by default).

  project() needs a point that keeps the main task and every bound, \p feasible (the main part of
  the twist alone, once the caller has checked it), and solves from it by the primal active-set
  method (Nocedal and Wright, Numerical Optimization, Algorithm 16.3): every iterate keeps every
  bound, at most kMaxIterations of them, each a solve of at most 6 x 6; it starts with the bounds
  of the previous answer that bind at \p feasible. When \p desired is within every bound it is the
  answer and nothing is solved.

  Why not ViSP's vpQuadProg (measured, docs/loops.md): its active-set loop has no bound on its
  iterations (one Viper 850 run never returned from it), it prints to std::cout when it finds no
  feasible start, which it then seeks with a simplex (milliseconds), and it allocates at every
  iteration.
*/
class TwistProjection
{
public:
  /*! What project() did. */
  enum class Outcome {
    Inside, //!< the desired twist was within every bound: x = x_d, no solver call
    Solved, //!< the solution, within every bound and the main task
    Failed  //!< no solution within kMaxIterations, a singular step, or \p feasible outside the bounds: x untouched
  };

  /*! Removes every bound (the rows of C). */
  void clearBounds();
  /*! Adds the bound \f$ \mathbf{a}^T\mathbf{x} \le c \f$ (\p a: 6 finite entries, \p c finite;
      std::invalid_argument otherwise). */
  void addBound(const double *a, double c);
  /*! The bounds set since clearBounds(). */
  unsigned int boundCount() const { return m_count; }
  /*! Their rows, C (boundCount() x 6). */
  vpMatrix boundRows() const;
  /*! Their right-hand sides, c (boundCount()). */
  vpColVector boundLimits() const;

  /*!
    The twist x (6) nearest \p desired (6) with M x = M desired and every bound kept. \p main: the
    rows of M (k x 6, k < 6, independent; 0 rows: no main task), \p feasible: a twist (6) that
    keeps every bound and M feasible = M desired. Returns Outcome::Failed, \p x untouched, when no
    solution is found within kMaxIterations or \p feasible breaks a bound. Throws
    std::invalid_argument for wrong sizes or non-finite entries.
  */
  Outcome project(const vpMatrix &main, const vpColVector &desired, const vpColVector &feasible, vpColVector &x);

  /*! True when the twist \p x (6 entries) keeps every bound, to kTolerance: the solver's answers on a bound
      count as within it. */
  bool satisfied(const double *x) const;
  /*! The largest step l >= 0 with every bound kept at from + l dir (\p from within them), at most
      \p cap (>= 0, std::invalid_argument otherwise): where the bounds let a motion along \p dir go
      (6 entries each). */
  double largestStep(const double *from, const double *dir, double cap) const;

  /*! The diagonal of W (6 positive entries): how much a departure from the desired twist costs,
      per component. */
  void setWeights(const double *w);

  /*! Calls of project() that reached the solver. */
  unsigned int solverCalls() const { return m_solverCalls; }

  /*! How close (relative to max(1, |c|)) a bound counts as binding, and how small a step counts as
      none: far above the rounding of 6 x 6 solves, far below any speed a robot resolves. */
  static constexpr double kTolerance = 1e-9;
  /*! The most iterations of one project(): each adds or drops a bound, and an answer needs at most
      6 binding; far beyond what the periods of a run need (docs/loops.md). */
  static constexpr unsigned int kMaxIterations = 64;

private:
  bool step(const double *g, double *p, double *multipliers) const; // the working set's step and multipliers

  vpMatrix m_C, m_M;
  vpColVector m_c;
  double m_weights[6] = {1, 1, 1, 1, 1, 1};
  unsigned int m_working[6] = {0, 0, 0, 0, 0, 0}; // the bounds held as equalities, indices into C
  unsigned int m_workingCount = 0, m_count = 0, m_mainCount = 0, m_solverCalls = 0;
};
} // namespace visp_active
