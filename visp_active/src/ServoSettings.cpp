#include <visp_active/SecondOrderIbvs.h>
#include <visp_active/ServoSettings.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace visp_active
{
void ServoSettings::validate() const
{
  const std::pair<double, const char *> positives[] = {
      {chiHat0, "observer.chi_hat0"}, {alpha, "observer.alpha"},     {d, "observer.d"},
      {kp, "control.kp"},             {kv, "control.kv"},            {k, "active.k"},
      {gamma, "active.gamma"},        {kSigma, "active.k_sigma"},    {kd, "active.k_d"},
      {nuSwitch, "switching.nu_switch"}, {kAlign, "switching.k_align"}, {dt, "simulation.dt"},
      {lostTimeout, "tracking.lost_timeout"}, {brakeRate, "tracking.brake_rate"}};
  for (const auto &[value, key] : positives)
    requirePositive(value, key);
  if (!(thresholdOff > 0 && thresholdOff < 1))
    throw std::invalid_argument("active.threshold_off must lie in (0, 1), got " + std::to_string(thresholdOff));
  if (!(thresholdOn >= thresholdOff && thresholdOn < 1))
    throw std::invalid_argument("active.threshold_on must lie in [active.threshold_off, 1), got " +
                                std::to_string(thresholdOn));
  if (!(seed >= 0) || !std::isfinite(seed))
    throw std::invalid_argument("active.seed must be >= 0, got " + std::to_string(seed));
  if (!(swirlLimit >= 0) || !std::isfinite(swirlLimit))
    throw std::invalid_argument("switching.swirl_limit must be >= 0 (0: none), got " + std::to_string(swirlLimit));
  if (!(alignRatio > 0 && alignRatio < 1))
    throw std::invalid_argument("switching.align_ratio must lie in (0, 1), got " + std::to_string(alignRatio));
  if (!(nuFloor > 0 && nuFloor < nuSwitch))
    throw std::invalid_argument("switching.nu_floor must lie in (0, switching.nu_switch), got " +
                                std::to_string(nuFloor));
}
} // namespace visp_active
