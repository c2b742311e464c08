#include "casters.h"

#include <visp_active/core/ActiveCost.h>

namespace py = pybind11;
using visp_active::ActiveCost;

void bindActiveCost(py::module_ &m)
{
  py::class_<ActiveCost>(m, "ActiveCost", "V(u) = k_sigma gamma log((gamma + sigma^2)/gamma) - k_d/2 |u|^2, r = k grad V")
      .def(py::init<double, double, double, double, double>(), py::arg("k"), py::arg("k_sigma"), py::arg("gamma"),
           py::arg("k_d"), py::arg("k_e") = 0.0)
      .def(
          "add_swirl_penalty",
          [](const ActiveCost &c, const vpColVector &e, const vpColVector &eDot, const vpMatrix &L, vpColVector r) {
            c.addSwirlPenalty(e, eDot, L, r);
            return r;
          },
          py::arg("e"), py::arg("e_dot"), py::arg("L"), py::arg("r"),
          "r plus k grad of -(k_e / 2) |e_perp|^2 / nu^2, e_perp = e' - (e^T e' / nu^2) e (returns the sum)")
      .def("ascent_ratio", &ActiveCost::ascentRatio, py::arg("s"), py::arg("u"), py::arg("P"),
           "|P grad V_sigma| / (k_sigma |v|): about 2 for a lateral motion, near 0 where the ascent is stuck")
      .def("seed_direction", &ActiveCost::seedDirection, py::arg("s"), py::arg("u"), py::arg("P"),
           "unit direction of the null space along which sigma^2 grows fastest, nearest the twist")
      .def("value", &ActiveCost::value, py::arg("s"), py::arg("u"))
      .def("gradient", py::overload_cast<const vpColVector &, const vpColVector &>(&ActiveCost::gradient, py::const_), py::arg("s"), py::arg("u"))
      .def("term", py::overload_cast<const vpColVector &, const vpColVector &, bool>(&ActiveCost::term, py::const_), py::arg("s"), py::arg("u"), py::arg("active"))
      .def_property_readonly("k", &ActiveCost::k)
      .def_property_readonly("k_sigma", &ActiveCost::kSigma)
      .def_property_readonly("gamma", &ActiveCost::gamma)
      .def_property_readonly("k_d", &ActiveCost::kD)
      .def_property_readonly("k_e", &ActiveCost::kE);
}
