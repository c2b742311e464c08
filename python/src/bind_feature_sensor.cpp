#include "casters.h"

#include <visp_active/FeatureSensor.h>

namespace py = pybind11;
using visp_active::FeatureSensor;
using visp_active::GeometricSensor;
using visp_active::ImageSensor;
using visp_active::ImageSettings;

void bindFeatureSensor(py::module_ &m)
{
  py::class_<FeatureSensor, std::shared_ptr<FeatureSensor>>(m, "FeatureSensor", "Source of the point features")
      .def_property_readonly("_address", visp_active_py::address<FeatureSensor>())
      .def_property_readonly("period", &FeatureSensor::period)
      .def_property_readonly("latency", &FeatureSensor::latency, "s from a frame's exposure to its arrival")
      .def_property_readonly("mode", &FeatureSensor::mode);
  py::class_<GeometricSensor, FeatureSensor, std::shared_ptr<GeometricSensor>>(m, "GeometricSensor",
                                                                               "Exact projection every step")
      .def(py::init<const visp_active::Scenario &, double, double>(), py::arg("scenario"), py::arg("rate") = 0.0,
           py::arg("latency") = 0.0);
  auto image = py::class_<ImageSettings>(m, "ImageSettings", "Camera, faults and detector of image mode")
      .def(py::init<>())
      .def_readwrite("texture", &ImageSettings::texture)
      .def_readwrite("camera", &ImageSettings::camera)
      .def_readwrite("rate", &ImageSettings::rate)
      .def_readwrite("latency", &ImageSettings::latency, "camera.latency (s): from a frame's exposure to its arrival")
      .def_readwrite("faults", &ImageSettings::faults)
      .def_readwrite("drop_rate", &ImageSettings::dropRate)
      .def_readwrite("detector", &ImageSettings::detector)
      .def_readwrite("search_window", &ImageSettings::searchWindow,
                     "search first around the corners the controller predicts; False: always the whole image")
      .def("validate", &ImageSettings::validate);
  visp_active_py::definePickle<ImageSettings>(image);
  py::class_<ImageSensor, FeatureSensor, std::shared_ptr<ImageSensor>>(m, "ImageSensor",
                                                                       "Rendered AprilTag detected by ViSP")
      .def(py::init<const ImageSettings &, const visp_active::Scenario &>(), py::arg("settings"), py::arg("scenario"))
      .def_property_readonly("image", &ImageSensor::image, "last rendered frame")
      .def_property_readonly("frames", &ImageSensor::frames)
      .def_property_readonly("detections", &ImageSensor::detections)
      .def_property_readonly("window_detections", &ImageSensor::windowDetections,
                             "frames in which the tag was found in the predicted window")
      .def_property_readonly("render_seconds", &ImageSensor::renderSeconds)
      .def_property_readonly("detect_seconds", &ImageSensor::detectSeconds);
}
