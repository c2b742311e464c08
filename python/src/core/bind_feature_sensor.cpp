#include "casters.h"

#include <visp_active/core/FeatureSensor.h>

namespace py = pybind11;
using visp_active::FeatureSensor;

void bindFeatureSensor(py::module_ &m)
{
  py::class_<FeatureSensor, std::shared_ptr<FeatureSensor>>(m, "FeatureSensor", "Source of the point features")
      .def_property_readonly("_address", visp_active_py::address<FeatureSensor>())
      .def("frame_due", &FeatureSensor::frameDue, py::arg("k"), py::arg("dt"), "whether control step k takes a frame")
      .def("frame_due_at", &FeatureSensor::frameDueAt, py::arg("t_previous"), py::arg("t"),
           "whether a frame falls in (t_previous, t]")
      .def(
          "measure",
          [](FeatureSensor &sensor, const vpHomogeneousMatrix &cMo) -> py::object {
            vpColVector s;
            if (!sensor.measure(cMo, s))
              return py::none();
            return py::cast(s);
          },
          py::arg("cMo"), "the features seen from cMo (2N, normalized), None when there is no measurement")
      .def("error_floor", &FeatureSensor::errorFloor, py::arg("cdMo"),
           "the floor this sensor sets on nu near the goal cdMo (RMS error norm of its features; 0 for exact "
           "features, NaN when it cannot tell)")
      .def("predict", &FeatureSensor::predict, py::arg("s"), "where the controller expects the features next")
      .def("write_frame", &FeatureSensor::writeFrame, py::arg("path"),
           "writes the last frame's image to path; False when the sensor has none")
      .def_property_readonly("period", &FeatureSensor::period)
      .def_property_readonly("rate", &FeatureSensor::rate, "frames per second; 0 for every control step")
      .def_property_readonly("mode", &FeatureSensor::mode);
}
