#include "casters.h"

#include <visp_active/core/FeatureSensor.h>

namespace py = pybind11;
using visp_active::FeatureSensor;

void bindFeatureSensor(py::module_ &m)
{
  py::class_<FeatureSensor, std::shared_ptr<FeatureSensor>>(m, "FeatureSensor", "Source of the point features")
      .def_property_readonly("_address", visp_active_py::address<FeatureSensor>())
      .def_property_readonly("period", &FeatureSensor::period)
      .def_property_readonly("mode", &FeatureSensor::mode);
}
