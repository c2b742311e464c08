#include "casters.h"

#include <visp_active/core/AlignmentTask.h>

namespace py = pybind11;
using visp_active::AlignmentTask;

void bindAlignmentTask(py::module_ &m)
{
  py::class_<AlignmentTask>(m, "AlignmentTask", "Intermediate phase aligning e' with e before law (3)")
      .def(py::init<double>(), py::arg("k_align"))
      .def_static("perpendicular_error_norm", &AlignmentTask::perpendicularErrorNorm, py::arg("e"), py::arg("e_dot"))
      .def_static("perpendicular_error", &AlignmentTask::perpendicularError, py::arg("e"), py::arg("e_dot"))
      .def("acceleration", py::overload_cast<const visp_active::NormTask &, const vpColVector &, const vpMatrix &, const vpMatrix &,
                                             const vpColVector &>(&AlignmentTask::acceleration, py::const_), py::arg("task"), py::arg("e"), py::arg("L"),
           py::arg("L_dot"), py::arg("u"))
      .def_property_readonly("k_align", &AlignmentTask::kAlign);
}
