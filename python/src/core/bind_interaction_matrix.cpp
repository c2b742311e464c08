#include "casters.h"

#include <visp_active/core/InteractionMatrix.h>

namespace py = pybind11;
using visp_active::InteractionMatrix;

void bindInteractionMatrix(py::module_ &m)
{
  py::class_<InteractionMatrix>(m, "InteractionMatrix", "L(s, chi) of point features (s' = L u) and its derivative")
      .def_static("compute", py::overload_cast<const vpColVector &, const vpColVector &>(&InteractionMatrix::compute), py::arg("s"), py::arg("chi"), "L, 2N x 6")
      .def_static("derivative", py::overload_cast<const vpColVector &, const vpColVector &, const vpColVector &, const vpColVector &>(
                                         &InteractionMatrix::derivative), py::arg("s"), py::arg("chi"), py::arg("s_dot"),
                  py::arg("chi_dot"), "L', 2N x 6");
}
