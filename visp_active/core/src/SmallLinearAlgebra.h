// The 6-dimensional algebra of the control step, allocation-free.
//
// The laws work on L (2N x 6) only through L^T L and L^T b, which are sums over the rows of L: those
// sums are loops here, each row being one feature's equation, and what remains is 6x6 (or 5x5)
// algebra in Eigen's fixed-size types, which live on the stack. Eigen rather than hand-written
// factorisations: its LLT and condition estimate are tested code, it is header-only and ViSP 3.5
// already depends on it (VISP_HAVE_EIGEN3), and none of it shows in our public headers.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpRowVector.h>

namespace visp_active
{
namespace detail
{
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using RowMap = Eigen::Map<const Eigen::Matrix<double, 1, 6>>;

/*! Row r of a matrix with 6 columns (vpMatrix stores rows contiguously), without a copy. */
inline RowMap row(const vpMatrix &M, unsigned int r) { return RowMap(M[r]); }
/*! A 6-vector of ViSP's as an Eigen vector, without a copy. */
inline Eigen::Map<const Vector6> map6(const vpColVector &v) { return Eigen::Map<const Vector6>(v.data); }
inline Eigen::Map<const Vector6> map6(const vpRowVector &v) { return Eigen::Map<const Vector6>(v.data); }
inline Eigen::Map<Vector6> map6(vpColVector &v) { return Eigen::Map<Vector6>(v.data); }

/*! Sum of a_i b_i over n entries. */
inline double dot(const double *a, const double *b, unsigned int n)
{
  double sum = 0;
  for (unsigned int i = 0; i < n; ++i)
    sum += a[i] * b[i];
  return sum;
}

/*! The normal equations of the least squares L x = b, b given row by row (b(r) for feature row r):
    G = L^T L and g = L^T b, L having 6 columns. */
template <class Rhs>
void normalEquations(const vpMatrix &L, Rhs b, Matrix6 &G, Vector6 &g)
{
  G.setZero();
  g.setZero();
  for (unsigned int r = 0; r < L.getRows(); ++r) {
    G.noalias() += row(L, r).transpose() * row(L, r);
    g += b(r) * row(L, r).transpose();
  }
}

/*! b(0), ..., b(m - 1) as a vector: the right-hand side for ViSP's SVD when the normal equations
    are not trusted. */
template <class Rhs>
vpColVector stackRows(unsigned int m, Rhs b)
{
  vpColVector v(m);
  for (unsigned int r = 0; r < m; ++r)
    v[r] = b(r);
  return v;
}

/*! out := v, sized to 6 (allocates only the first time). */
inline void assign6(vpColVector &out, const Vector6 &v)
{
  out.resize(6, false);
  map6(out) = v;
}

/*! Below this reciprocal condition number of the normal matrix G = A^T A its Cholesky solve is not
    trusted and the callers fall back on ViSP's SVD: the square of vpMatrix::pseudoInverse's default
    singular-value threshold (1e-6), as G squares the singular values of A. In the normal
    equations the error grows like cond(A)^2 eps, at most 1e-4 then; the scenarios have cond(L)
    below 1e3 (1e-10 relative). */
constexpr double kMinReciprocalCondition = 1e-12;

/*! Solves G x = g for a symmetric positive definite G by Cholesky; false when G is numerically
    singular (see kMinReciprocalCondition), x then untouched. */
template <int Dim>
bool solveSymmetric(const Eigen::Matrix<double, Dim, Dim> &G, const Eigen::Matrix<double, Dim, 1> &g,
                    Eigen::Matrix<double, Dim, 1> &x)
{
  const Eigen::LLT<Eigen::Matrix<double, Dim, Dim>> llt(G);
  if (llt.info() != Eigen::Success || !(llt.rcond() >= kMinReciprocalCondition))
    return false;
  x = llt.solve(g);
  return true;
}
} // namespace detail
} // namespace visp_active
