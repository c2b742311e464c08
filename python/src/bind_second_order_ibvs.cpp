#include "casters.h"

#include <visp_active/SecondOrderIbvs.h>

namespace py = pybind11;
using visp_active::SecondOrderIbvs;

void bindSecondOrderIbvs(py::module_ &m)
{
  py::class_<SecondOrderIbvs>(m, "SecondOrderIbvs", "Classical second-order IBVS, eq. (3)")
      .def(py::init<double, double>(), py::arg("kp"), py::arg("kv"))
      .def("acceleration", py::overload_cast<const vpColVector &, const vpMatrix &, const vpMatrix &, const vpColVector &>(
                                           &SecondOrderIbvs::acceleration, py::const_), py::arg("e"), py::arg("L"), py::arg("L_dot"), py::arg("u"))
      .def_property_readonly("kp", &SecondOrderIbvs::kp)
      .def_property_readonly("kv", &SecondOrderIbvs::kv);
}
