#include "casters.h"

#include <visp_active/robots/FreeCamera.h>

namespace py = pybind11;
using visp_active::FreeCamera;

void bindFreeCamera(py::module_ &m)
{
  py::class_<FreeCamera, visp_active::Robot, std::shared_ptr<FreeCamera>>(
      m, "FreeCamera", "A camera moved by its twist: cMo <- exp(u dt)^-1 cMo (vpExponentialMap)")
      .def(py::init<const vpHomogeneousMatrix &, double, double>(), py::arg("cMo0"),
           py::arg("max_translation_speed") = 0.0, py::arg("max_rotation_speed") = 0.0,
           "speed limits in m/s and rad/s, 0 for none");
}
