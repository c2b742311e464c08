#include "casters.h"

#include <visp_active/core/ServoSettings.h>

namespace py = pybind11;
using visp_active::ServoSettings;

void bindServoSettings(py::module_ &m)
{
  py::enum_<visp_active::ExcitationMode>(m, "ExcitationMode", "how the active term spends the null space (active.excitation)")
      .value("GRADIENT", visp_active::ExcitationMode::Gradient, "the paper's r = k grad V, then the bounds")
      .value("BOUNDED", visp_active::ExcitationMode::Bounded,
             "the orbit of OrbitExcitation projected within the bounds and the main task (TwistProjection)");
  m.def("excitation_mode_name", &visp_active::excitationModeName, py::arg("mode"));
  m.def("excitation_mode_from_name", &visp_active::excitationModeFromName, py::arg("name"));
  py::class_<visp_active::SettingValue> value(m, "SettingValue",
                                              "a setting's value as data/paper.toml writes it: a number, a flag or a name");
  py::enum_<visp_active::SettingValue::Kind>(value, "Kind", "which of the three it is")
      .value("NUMBER", visp_active::SettingValue::Kind::Number)
      .value("FLAG", visp_active::SettingValue::Kind::Flag)
      .value("NAME", visp_active::SettingValue::Kind::Name);
  value.def(py::init<>())
      .def_readwrite("kind", &visp_active::SettingValue::kind)
      .def_readwrite("number", &visp_active::SettingValue::number)
      .def_readwrite("flag", &visp_active::SettingValue::flag)
      .def_readwrite("name", &visp_active::SettingValue::name);
  auto servo = py::class_<ServoSettings>(m, "ServoSettings",
                            "Gains and switches of ActiveServo (the paper gives the laws; the defaults are ours). "
                            "Each field's TOML key is in data/paper.toml.")
      .def(py::init<>())
      .def_readwrite("kp", &ServoSettings::kp, "control.kp: proportional gain of laws (3) and (4)")
      .def_readwrite("kv", &ServoSettings::kv, "control.kv: derivative gain of laws (3) and (4)")
      .def_readwrite("alpha", &ServoSettings::alpha, "observer.alpha: estimation gain of eq. (2)")
      .def_readwrite("d", &ServoSettings::d, "observer.d: gain of the image direction the motion does not excite")
      .def_readwrite("chi_hat0", &ServoSettings::chiHat0, "observer.chi_hat0: initial inverse depth (1/m)")
      .def_readwrite("k", &ServoSettings::k, "active.k: gradient step of r = k grad V")
      .def_readwrite("gamma", &ServoSettings::gamma, "active.gamma: saturation of the log reward of V")
      .def_readwrite("k_sigma", &ServoSettings::kSigma, "active.k_sigma: weight of the excitation reward of V")
      .def_readwrite("k_d", &ServoSettings::kD, "active.k_d: damping of the whole twist in V")
      .def_readwrite("k_e", &ServoSettings::kE, "active.k_e: weight of the swirl penalty in V; 0: none")
      .def_readwrite("excitation", &ServoSettings::excitation, "active.excitation: gradient or bounded")
      .def_readwrite("turn_rate", &ServoSettings::turnRate,
                     "active.turn_rate (rad/s): the fastest the bounded excitation's direction turns")
      .def_readwrite("fov_margin", &ServoSettings::fovMargin,
                     "active.fov_margin (pixels): the bounded excitation keeps the features this far inside the image")
      .def_readwrite("camera", &ServoSettings::camera, "camera.*: the image the features must stay in")
      .def_readwrite("activation", &ServoSettings::activation, "active.activation")
      .def_readwrite("threshold_on", &ServoSettings::thresholdOn,
                     "active.threshold_on: the optimisation turns on again above this")
      .def_readwrite("threshold_off", &ServoSettings::thresholdOff,
                     "active.threshold_off: the optimisation turns off below this")
      .def_readwrite("seed", &ServoSettings::seed, "active.seed (m/s): the speed the seed brings a stuck ascent to")
      .def_readwrite("orbit_speed", &ServoSettings::orbitSpeed,
                     "active.orbit_speed (m/s): the orbit's lateral speed below nu_switch while the estimate is poor")
      .def_readwrite("nu_switch", &ServoSettings::nuSwitch, "switching.nu_switch: law (4) is left below this nu")
      .def_readwrite("align_ratio", &ServoSettings::alignRatio, "switching.align_ratio: rho of the alignment test")
      .def_readwrite("nu_floor", &ServoSettings::nuFloor, "switching.nu_floor: law (3) below this nu, aligned or not")
      .def_readwrite("k_align", &ServoSettings::kAlign, "switching.k_align: rate (1/s) of the alignment phase")
      .def_readwrite("swirl_limit", &ServoSettings::swirlLimit,
                     "switching.swirl_limit (rad/s): above it the alignment law takes over the norm phase")
      .def_readwrite("align_when_inactive", &ServoSettings::alignWhenInactive, "switching.align_when_inactive")
      .def_readwrite("lost_timeout", &ServoSettings::lostTimeout, "tracking.lost_timeout (s)")
      .def_readwrite("startup_timeout", &ServoSettings::startupTimeout,
                     "tracking.startup_timeout (s): how long to wait for the first measurement; 0: however long")
      .def_readwrite("brake_rate", &ServoSettings::brakeRate, "tracking.brake_rate (1/s)")
      .def_readwrite("max_latency", &ServoSettings::maxLatency,
                     "tracking.max_latency (s): how late a measurement may come; 0: none")
      .def_readwrite("dt", &ServoSettings::dt, "simulation.dt: the nominal control period (s)")
      .def_readwrite("max_translation_speed", &ServoSettings::maxTranslationSpeed,
                     "control.max_translation_speed (m/s): bound of the command's |v|, the null-space part first; 0: none")
      .def_readwrite("max_rotation_speed", &ServoSettings::maxRotationSpeed,
                     "control.max_rotation_speed (rad/s): the same for |w|; 0: none")
      .def_readwrite("limit_rate", &ServoSettings::limitRate,
                     "active.limit_rate (1/s): rate of recovery of a margin of MotionLimits below its band")
      .def_readwrite("divergence_speed", &ServoSettings::divergenceSpeed,
                     "limits.max_speed (m/s): a command beyond it has diverged")
      .def_readwrite("divergence_rotation_speed", &ServoSettings::divergenceRotationSpeed,
                     "limits.max_rotation_speed (rad/s)")
      .def_readwrite("max_inverse_depth", &ServoSettings::maxInverseDepth,
                     "limits.max_inverse_depth (1/m): chi_hat must stay in (0, this]")
      .def("validate", &ServoSettings::validate, "raises ValueError naming the TOML key of a value out of range")
      .def("set_key", &ServoSettings::setKey, py::arg("key"), py::arg("value"),
           "sets the setting of key (one of key_values') to a SettingValue; ValueError naming the key")
      .def_property_readonly(
          "key_values",
          [](const ServoSettings &s) {
            py::dict values;
            for (const auto &[key, v] : s.keyValues())
              values[py::str(key)] = v.kind == visp_active::SettingValue::Kind::Number ? py::object(py::float_(v.number))
                                     : v.kind == visp_active::SettingValue::Kind::Flag ? py::object(py::bool_(v.flag))
                                                                                        : py::object(py::str(v.name));
            return values;
          },
          "data/paper.toml's keys of the servo but camera.* and simulation.dt, each with its value as Python "
          "reads the file's (float, bool or str): what a recording carries ([servo])");
  visp_active_py::definePickle<ServoSettings>(servo);
}
