/*!
  \file Checks.h
  \brief Argument checks shared by the classes: clear errors instead of undefined behaviour.
*/
#pragma once

#include <string>

#include <visp3/core/vpArray2D.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

namespace visp_active
{
/*! Largest magnitude accepted in the inputs of the linear algebra (interaction matrices, errors,
    twists): physical values are below 1e6 (inverse depths under 1e4 1/m, features under 1e2), and
    beyond about 1e150 the squares inside ViSP's SVD overflow and the decomposition fails. */
constexpr double kMaxMagnitude = 1e12;

/*! \p value as the error messages print it, in its shortest form (1e-09, 0.1, 4294.97): not
    std::to_string's fixed six decimals, which show 1e-9 as 0.000000. */
std::string formatNumber(double value);

/*! The shortest text that reads back as the same double, as Python's repr writes it (fixed for
    1e-4 <= |x| < 1e16, else scientific: 0.0005, 1e-05), but an integral value without ".0" (2):
    what a recording writes, and what its messages show of a stamp (not 0.00050000000000000001). */
std::string exactNumber(double value);

/*! Throws std::invalid_argument naming \p what unless \p value is a positive finite number. */
void requirePositive(double value, const char *what);

/*! Throws std::invalid_argument naming \p what unless \p value is a finite number >= 0. */
void requireNonNegative(double value, const char *what);

/*! Throws std::invalid_argument naming \p what unless its \p n entries are finite. */
void requireFinite(const double *values, unsigned int n, const char *what);

/*! Throws std::invalid_argument unless e is 2N, L and Ldot are 2N x 6 and u is 6. */
void checkTaskSizes(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
                    const char *where);

/*! Throws std::domain_error naming \p what unless every entry is finite and at most kMaxMagnitude
    in magnitude: what goes into a pseudo-inverse. */
void requireUsable(const vpArray2D<double> &a, const char *what);

/*! Turns GSL's default error handler, which aborts the process (ViSP's SVD may run on GSL), into
    error codes once; the callers check the results. Cheap after the first call. */
void guardLinearAlgebra();
} // namespace visp_active
