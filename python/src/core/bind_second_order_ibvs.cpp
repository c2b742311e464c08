#include "casters.h"

#include <visp_active/core/SecondOrderIbvs.h>

namespace py = pybind11;
using visp_active::SecondOrderIbvs;

void bindSecondOrderIbvs(py::module_ &m)
{
  py::class_<SecondOrderIbvs>(m, "SecondOrderIbvs", "Classical second-order IBVS, eq. (3)")
      .def_static(
          "freed_projector",
          [](const vpMatrix &L, unsigned int freed) {
            vpMatrix P;
            SecondOrderIbvs::freedProjector(L, freed, P);
            return P;
          },
          py::arg("L"), py::arg("freed"), "the projector onto L's `freed` weakest right singular vectors (6x6)")
      .def(py::init<double, double>(), py::arg("kp"), py::arg("kv"))
      .def("acceleration", py::overload_cast<const vpColVector &, const vpMatrix &, const vpMatrix &, const vpColVector &>(
                                           &SecondOrderIbvs::acceleration, py::const_), py::arg("e"), py::arg("L"), py::arg("L_dot"), py::arg("u"))
      .def(
          "acceleration",
          [](const SecondOrderIbvs &law, const vpColVector &e, const vpMatrix &L, const vpMatrix &Ldot,
             const vpColVector &u, const vpColVector &r, unsigned int freed) {
            vpColVector out;
            law.acceleration(e, L, Ldot, u, r, freed, out);
            return out;
          },
          py::arg("e"), py::arg("L"), py::arg("L_dot"), py::arg("u"), py::arg("r"), py::arg("freed"),
          "eq. (3) on the dominant directions of L, its `freed` weakest left to r (ours)")
      .def_property_readonly("kp", &SecondOrderIbvs::kp)
      .def_property_readonly("kv", &SecondOrderIbvs::kv);
}
