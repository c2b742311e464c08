#include "casters.h"

#include <visp_active/core/SwitchingPhases.h>

namespace py = pybind11;
using visp_active::Phase;
using visp_active::SwitchingPhases;

void bindSwitchingPhases(py::module_ &m)
{
  py::enum_<Phase>(m, "Phase")
      .value("NORM", Phase::Norm)
      .value("ALIGN", Phase::Align)
      .value("CLASSICAL", Phase::Classical);
  m.def("phase_name", &visp_active::phaseName, py::arg("phase"));
  py::class_<SwitchingPhases>(m, "SwitchingPhases", "Forward switching norm -> align -> classical")
      .def(py::init<double, double, double, bool>(), py::arg("nu_switch"), py::arg("align_ratio"), py::arg("nu_floor"),
           py::arg("align_when_inactive"))
      .def(py::init<const visp_active::ServoSettings &>(), py::arg("settings"), "the switching.* thresholds of settings")
      .def_property_readonly("_address", visp_active_py::address<SwitchingPhases>())
      .def("update", &SwitchingPhases::update, py::arg("t"), py::arg("e"), py::arg("e_dot"), py::arg("L"),
           py::arg("active") = false)
      .def_property_readonly("reentries", &SwitchingPhases::reentries)
      .def_static("unreachable_fraction", &SwitchingPhases::unreachableFraction, py::arg("e"), py::arg("L"))
      .def_property_readonly("phase", &SwitchingPhases::phase)
      .def_property_readonly("switch_time", &SwitchingPhases::switchTime)
      .def_property_readonly("classical_time", &SwitchingPhases::classicalTime)
      .def_property_readonly("alignment_forced", &SwitchingPhases::alignmentForced)
      .def_property_readonly("nu_switch", &SwitchingPhases::nuSwitch)
      .def_property_readonly("align_ratio", &SwitchingPhases::alignRatio)
      .def_property_readonly("nu_floor", &SwitchingPhases::nuFloor)
      .def_property_readonly("align_when_inactive", &SwitchingPhases::alignWhenInactive);
}
