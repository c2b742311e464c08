#include <visp_active/core/CameraSettings.h>
#include <visp_active/internal/Checks.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace visp_active
{
namespace
{
void requireSide(unsigned int side, const char *key)
{
  if (side < 16 || side > CameraSettings::kMaxSide)
    throw std::invalid_argument(std::string(key) + " must lie in [16, " + std::to_string(CameraSettings::kMaxSide) +
                                "] pixels (the AprilTag detector's limit), got " + std::to_string(side));
}
} // namespace

void CameraSettings::validate() const
{
  requireSide(width, "camera.width");
  requireSide(height, "camera.height");
  if (static_cast<double>(width) * height > kMaxPixels)
    throw std::invalid_argument("camera.width x camera.height = " + std::to_string(width) + " x " +
                                std::to_string(height) + " is more than the " + formatNumber(kMaxPixels / 1048576) +
                                " Mpx a frame may have");
  requirePositive(px, "camera.px");
  requirePositive(py, "camera.py");
  if (!std::isfinite(u0) || !std::isfinite(v0))
    throw std::invalid_argument("camera.u0 and camera.v0 must be finite");
}
} // namespace visp_active
