#include "casters.h"

#include <visp_active/core/ActivationCriterion.h>

namespace py = pybind11;
using visp_active::ActivationCriterion;

void bindActivationCriterion(py::module_ &m)
{
  py::class_<ActivationCriterion> cls(m, "ActivationCriterion", "When the active term is on");
  py::enum_<ActivationCriterion::Mode>(cls, "Mode")
      .value("EXCITATION", ActivationCriterion::Mode::Excitation)
      .value("ORACLE", ActivationCriterion::Mode::Oracle)
      .value("ALWAYS", ActivationCriterion::Mode::Always);
  cls.def_property_readonly("_address", visp_active_py::address<ActivationCriterion>());
  cls.def(py::init<ActivationCriterion::Mode, double, double, double>(), py::arg("mode"), py::arg("threshold_on"),
          py::arg("threshold_off"), py::arg("alpha"))
      .def("update", &ActivationCriterion::update, py::arg("predicted_error"), py::arg("xi"), py::arg("chi_hat"),
           py::arg("chi") = vpColVector(),
           "decision for this step from the observer's predicted error, innovation xi and estimate chi_hat "
           "(chi: the truth, for the oracle)")
      .def_property_readonly("restarted", &ActivationCriterion::restarted,
                             "the last update found the estimate poor again: restart the predicted error")
      .def_property_readonly("error_estimate", &ActivationCriterion::errorEstimate)
      .def_property_readonly("reactivations", &ActivationCriterion::reactivations)
      .def_property_readonly("active", &ActivationCriterion::active)
      .def_property_readonly("indicator", &ActivationCriterion::indicator)
      .def_property_readonly("mode", &ActivationCriterion::mode)
      .def_property_readonly("threshold_on", &ActivationCriterion::thresholdOn)
      .def_property_readonly("threshold_off", &ActivationCriterion::thresholdOff)
      .def_static("mode_name", &ActivationCriterion::modeName, py::arg("mode"))
      .def_static("mode_from_name", &ActivationCriterion::modeFromName, py::arg("name"));
}
