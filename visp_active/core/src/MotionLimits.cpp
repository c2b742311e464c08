#include <visp_active/core/MotionLimits.h>
#include <visp_active/internal/Checks.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace visp_active
{
namespace
{
void requireAllFinite(const vpArray2D<double> &a, const char *what)
{
  for (unsigned int i = 0; i < a.size(); ++i)
    if (!std::isfinite(a.data[i]))
      throw std::invalid_argument(std::string("MotionLimits: ") + what + " has a non-finite entry");
}
} // namespace

void MotionLimits::validate() const
{
  if (rates.getRows() != rateBound.size() || (rates.getRows() > 0 && rates.getCols() != 6))
    throw std::invalid_argument("MotionLimits: rates must be m x 6 with m = rateBound.size() = " +
                                std::to_string(rateBound.size()) + ", got " + std::to_string(rates.getRows()) + "x" +
                                std::to_string(rates.getCols()));
  if (marginRates.getRows() != margins.size() || bands.size() != margins.size() ||
      (marginRates.getRows() > 0 && marginRates.getCols() != 6))
    throw std::invalid_argument("MotionLimits: marginRates must be p x 6 with p = margins.size() = bands.size(), got " +
                                std::to_string(marginRates.getRows()) + "x" + std::to_string(marginRates.getCols()) +
                                ", " + std::to_string(margins.size()) + " margins and " + std::to_string(bands.size()) +
                                " bands");
  requireAllFinite(rates, "rates");
  requireAllFinite(marginRates, "marginRates");
  requireAllFinite(margins, "margins");
  for (unsigned int j = 0; j < rateBound.size(); ++j)
    requirePositive(rateBound[j], "MotionLimits: rateBound");
  for (unsigned int j = 0; j < bands.size(); ++j)
    requirePositive(bands[j], "MotionLimits: bands");
}
} // namespace visp_active
