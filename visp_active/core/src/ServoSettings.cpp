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

namespace
{
// One key of keyValues(): a number or a flag member, or one of the two named modes.
struct Key {
  const char *name;
  double ServoSettings::*number;
  bool ServoSettings::*flag;
  enum class Mode { None, Excitation, Activation } mode;
};

// data/paper.toml's order; camera.* and simulation.dt are the recording header's
const Key kKeys[] = {
    {"observer.alpha", &ServoSettings::alpha, nullptr, Key::Mode::None},
    {"observer.d", &ServoSettings::d, nullptr, Key::Mode::None},
    {"observer.chi_hat0", &ServoSettings::chiHat0, nullptr, Key::Mode::None},
    {"control.kp", &ServoSettings::kp, nullptr, Key::Mode::None},
    {"control.kv", &ServoSettings::kv, nullptr, Key::Mode::None},
    {"control.max_translation_speed", &ServoSettings::maxTranslationSpeed, nullptr, Key::Mode::None},
    {"control.max_rotation_speed", &ServoSettings::maxRotationSpeed, nullptr, Key::Mode::None},
    {"active.excitation", nullptr, nullptr, Key::Mode::Excitation},
    {"active.k", &ServoSettings::k, nullptr, Key::Mode::None},
    {"active.gamma", &ServoSettings::gamma, nullptr, Key::Mode::None},
    {"active.k_sigma", &ServoSettings::kSigma, nullptr, Key::Mode::None},
    {"active.k_d", &ServoSettings::kD, nullptr, Key::Mode::None},
    {"active.k_e", &ServoSettings::kE, nullptr, Key::Mode::None},
    {"active.activation", nullptr, nullptr, Key::Mode::Activation},
    {"active.threshold_on", &ServoSettings::thresholdOn, nullptr, Key::Mode::None},
    {"active.threshold_off", &ServoSettings::thresholdOff, nullptr, Key::Mode::None},
    {"active.seed", &ServoSettings::seed, nullptr, Key::Mode::None},
    {"active.limit_rate", &ServoSettings::limitRate, nullptr, Key::Mode::None},
    {"active.orbit_speed", &ServoSettings::orbitSpeed, nullptr, Key::Mode::None},
    {"active.turn_rate", &ServoSettings::turnRate, nullptr, Key::Mode::None},
    {"active.fov_margin", &ServoSettings::fovMargin, nullptr, Key::Mode::None},
    {"switching.nu_switch", &ServoSettings::nuSwitch, nullptr, Key::Mode::None},
    {"switching.align_ratio", &ServoSettings::alignRatio, nullptr, Key::Mode::None},
    {"switching.nu_floor", &ServoSettings::nuFloor, nullptr, Key::Mode::None},
    {"switching.k_align", &ServoSettings::kAlign, nullptr, Key::Mode::None},
    {"switching.swirl_limit", &ServoSettings::swirlLimit, nullptr, Key::Mode::None},
    {"switching.align_when_inactive", nullptr, &ServoSettings::alignWhenInactive, Key::Mode::None},
    {"tracking.lost_timeout", &ServoSettings::lostTimeout, nullptr, Key::Mode::None},
    {"tracking.startup_timeout", &ServoSettings::startupTimeout, nullptr, Key::Mode::None},
    {"tracking.brake_rate", &ServoSettings::brakeRate, nullptr, Key::Mode::None},
    {"tracking.max_latency", &ServoSettings::maxLatency, nullptr, Key::Mode::None},
    {"limits.max_speed", &ServoSettings::divergenceSpeed, nullptr, Key::Mode::None},
    {"limits.max_rotation_speed", &ServoSettings::divergenceRotationSpeed, nullptr, Key::Mode::None},
    {"limits.max_inverse_depth", &ServoSettings::maxInverseDepth, nullptr, Key::Mode::None},
};
} // namespace

std::vector<std::pair<std::string, SettingValue>> ServoSettings::keyValues() const
{
  std::vector<std::pair<std::string, SettingValue>> values;
  for (const Key &key : kKeys) {
    SettingValue v;
    if (key.number) {
      v.number = this->*key.number;
    } else if (key.flag) {
      v.kind = SettingValue::Kind::Flag;
      v.flag = this->*key.flag;
    } else {
      v.kind = SettingValue::Kind::Name;
      v.name = key.mode == Key::Mode::Excitation ? excitationModeName(excitation)
                                                  : ActivationCriterion::modeName(activation);
    }
    values.emplace_back(key.name, std::move(v));
  }
  return values;
}

void ServoSettings::setKey(const std::string &name, const SettingValue &value)
{
  for (const Key &key : kKeys) {
    if (name != key.name)
      continue;
    const SettingValue::Kind kind =
        key.number ? SettingValue::Kind::Number : key.flag ? SettingValue::Kind::Flag : SettingValue::Kind::Name;
    if (value.kind != kind)
      throw std::invalid_argument(name + ": expected " +
                                  (kind == SettingValue::Kind::Number ? "a number"
                                   : kind == SettingValue::Kind::Flag ? "true or false"
                                                                      : "a name"));
    try {
      if (key.number)
        this->*key.number = value.number;
      else if (key.flag)
        this->*key.flag = value.flag;
      else if (key.mode == Key::Mode::Excitation)
        excitation = excitationModeFromName(value.name);
      else
        activation = ActivationCriterion::modeFromName(value.name);
    } catch (const std::invalid_argument &err) {
      throw std::invalid_argument(name + ": " + err.what());
    }
    return;
  }
  throw std::invalid_argument("unknown setting '" + name + "'");
}
} // namespace visp_active
