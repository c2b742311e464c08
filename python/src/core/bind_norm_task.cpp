#include "casters.h"

#include <visp_active/core/NormTask.h>

namespace py = pybind11;
using visp_active::NormTask;

void bindNormTask(py::module_ &m)
{
  py::class_<NormTask>(m, "NormTask", "Error-norm main task with the large projection operator, eq. (4)")
      .def(py::init<double, double>(), py::arg("kp"), py::arg("kv"))
      .def("update", &NormTask::update, py::arg("e"), py::arg("L"), py::arg("L_dot"), py::arg("u"))
      .def("acceleration", py::overload_cast<const vpColVector &>(&NormTask::acceleration, py::const_), py::arg("r"))
      .def("project", py::overload_cast<const vpColVector &>(&NormTask::project, py::const_), py::arg("r"))
      .def_property_readonly("projector", py::overload_cast<>(&NormTask::projector, py::const_), "P (6x6), eq. (4)")
      .def_property_readonly("nu", &NormTask::nu)
      .def_property_readonly("nu_dot", &NormTask::nuDot)
      .def_property_readonly("jacobian", &NormTask::jacobian)
      .def_property_readonly("jacobian_derivative", &NormTask::jacobianDerivative)
      .def_property_readonly("jacobian_pseudo_inverse", &NormTask::jacobianPseudoInverse)
      .def_property_readonly("e_dot", &NormTask::eDot)
      .def_property_readonly("main_acceleration", &NormTask::mainAcceleration)
      .def_property_readonly("kp", &NormTask::kp)
      .def_property_readonly("kv", &NormTask::kv);
}
