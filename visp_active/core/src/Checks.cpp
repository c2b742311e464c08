#include <visp_active/internal/Checks.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <gsl/gsl_errno.h>

namespace visp_active
{
std::string formatNumber(double value)
{
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string exactNumber(double value)
{
  // the shortest digits, fixed where Python's repr writes them so (1e-4 <= |x| < 1e16), else scientific
  const double magnitude = std::abs(value);
  const bool fixed = magnitude == 0 || (magnitude >= 1e-4 && magnitude < 1e16);
  char text[64];
  const auto end =
      std::to_chars(text, text + sizeof text, value, fixed ? std::chars_format::fixed : std::chars_format::scientific)
          .ptr;
  return std::string(text, end);
}

void requirePositive(double value, const char *what)
{
  if (!(value > 0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(what) + " must be a positive finite number, got " + formatNumber(value));
}

void requireNonNegative(double value, const char *what)
{
  if (!(value >= 0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(what) + " must be a finite number >= 0, got " + formatNumber(value));
}

void requireFinite(const double *values, unsigned int n, const char *what)
{
  for (unsigned int i = 0; i < n; ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument(std::string(what) + " is not finite: entry " + std::to_string(i) + " is " +
                                  formatNumber(values[i]));
}

void checkTaskSizes(const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot, const vpColVector &u,
                    const char *where)
{
  if (L.getCols() == 6 && L.getRows() == e.size() && Ldot.getCols() == 6 && Ldot.getRows() == e.size() &&
      u.size() == 6 && e.size() > 0)
    return; // the stream below is built only on failure
  std::ostringstream msg;
  if (e.size() == 0)
    msg << "e is empty";
  else if (L.getCols() != 6 || L.getRows() != e.size())
    msg << "L is " << L.getRows() << "x" << L.getCols() << ", expected " << e.size() << "x6";
  else if (Ldot.getCols() != 6 || Ldot.getRows() != e.size())
    msg << "Ldot is " << Ldot.getRows() << "x" << Ldot.getCols() << ", expected " << e.size() << "x6";
  else
    msg << "u has " << u.size() << " entries, expected 6";
  throw std::invalid_argument(std::string(where) + ": " + msg.str());
}

void requireUsable(const vpArray2D<double> &a, const char *what)
{
  for (unsigned int i = 0; i < a.size(); ++i) {
    const double x = a.data[i];
    if (std::isfinite(x) && std::abs(x) <= kMaxMagnitude)
      continue;
    std::ostringstream msg;
    msg << what << " has an entry " << x << (std::isfinite(x) ? " beyond 1e12 in magnitude" : " that is not finite");
    throw std::domain_error(msg.str());
  }
}

void guardLinearAlgebra()
{
  static const bool installed = (gsl_set_error_handler_off(), true);
  (void)installed;
}
} // namespace visp_active
