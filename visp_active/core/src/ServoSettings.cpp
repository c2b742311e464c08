#include <visp_active/core/SecondOrderIbvs.h>
#include <visp_active/internal/Checks.h>
#include <visp_active/core/ServoSettings.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace visp_active
{
std::string excitationModeName(ExcitationMode mode)
{
  switch (mode) {
  case ExcitationMode::Gradient:
    return "gradient";
  case ExcitationMode::Bounded:
    return "bounded";
  }
  return "";
}

ExcitationMode excitationModeFromName(const std::string &name)
{
  for (ExcitationMode m : {ExcitationMode::Gradient, ExcitationMode::Bounded})
    if (excitationModeName(m) == name)
      return m;
  throw std::invalid_argument("unknown excitation '" + name + "': expected gradient or bounded");
}

void ServoSettings::validate() const
{
  const std::pair<double, const char *> positives[] = {
      {chiHat0, "observer.chi_hat0"}, {alpha, "observer.alpha"},     {d, "observer.d"},
      {kp, "control.kp"},             {kv, "control.kv"},            {k, "active.k"},
      {gamma, "active.gamma"},        {kSigma, "active.k_sigma"},    {kD, "active.k_d"},
      {nuSwitch, "switching.nu_switch"}, {kAlign, "switching.k_align"}, {dt, "simulation.dt"},
      {lostTimeout, "tracking.lost_timeout"}, {brakeRate, "tracking.brake_rate"}, {limitRate, "active.limit_rate"},
      {divergenceSpeed, "limits.max_speed"}, {divergenceRotationSpeed, "limits.max_rotation_speed"},
      {maxInverseDepth, "limits.max_inverse_depth"}, {orbitSpeed, "active.orbit_speed"}, {turnRate, "active.turn_rate"}};
  for (const auto &[value, key] : positives)
    requirePositive(value, key);
  if (!(dt >= 1e-6 && dt <= 0.1))
    throw std::invalid_argument("simulation.dt must lie in [1e-6, 0.1] s, got " + formatNumber(dt));
  // Explicit Euler follows a rate r only while r dt stays below 1; beyond, every run blows up.
  const std::pair<double, const char *> rates[] = {
      {kv, "control.kv"}, {std::sqrt(kp), "control.kp (as sqrt(kp))"}, {std::sqrt(alpha), "observer.alpha (as sqrt(alpha))"},
      {d, "observer.d"}, {k * kSigma, "active.k * active.k_sigma"}, {k * kD, "active.k * active.k_d"},
      {kAlign, "switching.k_align"}, {brakeRate, "tracking.brake_rate"}, {limitRate, "active.limit_rate"}};
  for (const auto &[rate, key] : rates)
    if (rate * dt > 1) {
      std::ostringstream msg;
      msg << key << " = " << rate << " /s is beyond what explicit Euler at simulation.dt = " << dt
          << " s can follow (rate x dt must stay at most 1)";
      throw std::invalid_argument(msg.str());
    }
  if (chiHat0 > 1e4)
    throw std::invalid_argument("observer.chi_hat0 must be at most 1e4 1/m (a depth of 0.1 mm), got " +
                                formatNumber(chiHat0));
  if (gamma > 1e6)
    throw std::invalid_argument("active.gamma must be at most 1e6, got " + formatNumber(gamma));
  if (!(thresholdOff > 0 && thresholdOff < 1))
    throw std::invalid_argument("active.threshold_off must lie in (0, 1), got " + formatNumber(thresholdOff));
  if (!(thresholdOn >= thresholdOff && thresholdOn < 1))
    throw std::invalid_argument("active.threshold_on must lie in [active.threshold_off, 1), got " +
                                formatNumber(thresholdOn));
  if (!(seed >= 0) || !std::isfinite(seed))
    throw std::invalid_argument("active.seed must be >= 0, got " + formatNumber(seed));
  const std::pair<double, const char *> optional[] = {{maxTranslationSpeed, "control.max_translation_speed"},
                                                      {maxRotationSpeed, "control.max_rotation_speed"},
                                                      {maxLatency, "tracking.max_latency"},
                                                      {startupTimeout, "tracking.startup_timeout"},
                                                      {kE, "active.k_e"}};
  for (const auto &[value, key] : optional)
    if (!(value >= 0) || !std::isfinite(value))
      throw std::invalid_argument(std::string(key) + " must be >= 0 (0: none), got " + formatNumber(value));
  if (!(swirlLimit >= 0) || !std::isfinite(swirlLimit))
    throw std::invalid_argument("switching.swirl_limit must be >= 0 (0: none), got " + formatNumber(swirlLimit));
  camera.validate();
  if (!(fovMargin >= 0) || !(2 * fovMargin < std::min(camera.width, camera.height)))
    throw std::invalid_argument("active.fov_margin must lie in [0, half the image's smaller side) pixels, got " +
                                formatNumber(fovMargin));
  if (!(alignRatio > 0 && alignRatio < 1))
    throw std::invalid_argument("switching.align_ratio must lie in (0, 1), got " + formatNumber(alignRatio));
  if (!(nuFloor > 0 && nuFloor < nuSwitch))
    throw std::invalid_argument("switching.nu_floor must lie in (0, switching.nu_switch), got " +
                                formatNumber(nuFloor));
}
} // namespace visp_active
