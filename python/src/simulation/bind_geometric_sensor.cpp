#include "casters.h"

#include <visp_active/simulation/GeometricSensor.h>

namespace py = pybind11;
using visp_active::FeatureSensor;
using visp_active::GeometricSensor;

void bindGeometricSensor(py::module_ &m)
{
  py::class_<GeometricSensor, FeatureSensor, std::shared_ptr<GeometricSensor>>(m, "GeometricSensor",
                                                                               "Exact projection every step")
      .def(py::init<const visp_active::Scenario &, double>(), py::arg("scenario"), py::arg("rate") = 0.0);
}
