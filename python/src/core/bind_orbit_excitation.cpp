#include "casters.h"

#include <visp_active/core/OrbitExcitation.h>

namespace py = pybind11;
using visp_active::OrbitExcitation;

void bindOrbitExcitation(py::module_ &m)
{
  py::class_<OrbitExcitation>(m, "OrbitExcitation",
                              "The bounded excitation's orbit: a lateral direction of the camera that turns slowly, "
                              "as fast as the bounds let it (OrbitExcitation.h)")
      .def(py::init<double>(), py::arg("turn_rate"))
      .def_property_readonly("_address", visp_active_py::address<OrbitExcitation>())
      .def("reset", &OrbitExcitation::reset, "forgets the direction: the next update picks the best at once")
      .def("update", &OrbitExcitation::update, py::arg("L"), py::arg("P"), py::arg("bounds"), py::arg("from_twist"),
           py::arg("speed"), py::arg("h"),
           "one period: the direction turned towards the one the bounds let go fastest, and twist along it")
      .def_property_readonly("twist", &OrbitExcitation::twist, "q(theta) (6): the orbit along the direction")
      .def_property_readonly("angle", &OrbitExcitation::angle, "theta (rad) in the camera's x-y plane")
      .def_property_readonly("reachable_speed", &OrbitExcitation::reachableSpeed,
                             "the lateral speed the bounds let the orbit reach (m/s)")
      .def_property_readonly("turn_rate", &OrbitExcitation::turnRate)
      .def_property_readonly_static("CANDIDATES", [](py::object) { return OrbitExcitation::kCandidates; })
      .def_property_readonly_static("LATERAL_WEIGHT", [](py::object) { return OrbitExcitation::kLateralWeight; })
      .def_property_readonly_static("REGULARISATION", [](py::object) { return OrbitExcitation::kRegularisation; });
}
