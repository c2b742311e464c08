#include "casters.h"

#include <visp_active/ServoSettings.h>

namespace py = pybind11;
using visp_active::ServoSettings;

void bindServoSettings(py::module_ &m)
{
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
      .def_readwrite("k_d", &ServoSettings::kd, "active.k_d: damping of the whole twist in V")
      .def_readwrite("activation", &ServoSettings::activation, "active.activation")
      .def_readwrite("threshold_on", &ServoSettings::thresholdOn,
                     "active.threshold_on: the optimisation turns on again above this")
      .def_readwrite("threshold_off", &ServoSettings::thresholdOff,
                     "active.threshold_off: the optimisation turns off below this")
      .def_readwrite("seed", &ServoSettings::seed, "active.seed (m/s): the speed the seed brings a stuck ascent to")
      .def_readwrite("nu_switch", &ServoSettings::nuSwitch, "switching.nu_switch: law (4) is left below this nu")
      .def_readwrite("align_ratio", &ServoSettings::alignRatio, "switching.align_ratio: rho of the alignment test")
      .def_readwrite("nu_floor", &ServoSettings::nuFloor, "switching.nu_floor: law (3) below this nu, aligned or not")
      .def_readwrite("k_align", &ServoSettings::kAlign, "switching.k_align: rate (1/s) of the alignment phase")
      .def_readwrite("swirl_limit", &ServoSettings::swirlLimit,
                     "switching.swirl_limit (rad/s): above it the alignment law takes over the norm phase")
      .def_readwrite("align_when_inactive", &ServoSettings::alignWhenInactive, "switching.align_when_inactive")
      .def_readwrite("lost_timeout", &ServoSettings::lostTimeout, "tracking.lost_timeout (s)")
      .def_readwrite("brake_rate", &ServoSettings::brakeRate, "tracking.brake_rate (1/s)")
      .def_readwrite("dt", &ServoSettings::dt, "simulation.dt: the control period (s)")
      .def("validate", &ServoSettings::validate, "raises ValueError naming the TOML key of a value out of range");
  visp_active_py::definePickle<ServoSettings>(servo);
}
