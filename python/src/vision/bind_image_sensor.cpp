#include "casters.h"

#include <visp_active/vision/ImageSensor.h>

namespace py = pybind11;
using visp_active::FeatureSensor;
using visp_active::ImageSensor;
using visp_active::ImageSettings;

void bindImageSensor(py::module_ &m)
{
  auto image = py::class_<ImageSettings>(m, "ImageSettings", "Faults, detector, rate and texture of image mode (the camera is the scenario's)")
      .def(py::init<>())
      .def_readwrite("texture", &ImageSettings::texture)
      .def_readwrite("rate", &ImageSettings::rate)
      .def_readwrite("faults", &ImageSettings::faults)
      .def_readwrite("drop_rate", &ImageSettings::dropRate)
      .def_readwrite("detector", &ImageSettings::detector)
      .def_readwrite("search_window", &ImageSettings::searchWindow,
                     "search first around the corners the controller predicts; False: always the whole image")
      .def("validate", py::overload_cast<>(&ImageSettings::validate, py::const_))
      .def("validate", py::overload_cast<const visp_active::CameraSettings &>(&ImageSettings::validate, py::const_),
           py::arg("camera"), "also the camera and the faults' blur against its image");
  visp_active_py::definePickle<ImageSettings>(image);
  py::class_<ImageSensor, FeatureSensor, std::shared_ptr<ImageSensor>>(m, "ImageSensor",
                                                                       "Rendered AprilTag detected by ViSP")
      .def(py::init<const ImageSettings &, const visp_active::CameraSettings &, const vpMatrix &>(),
           py::arg("settings"), py::arg("camera"), py::arg("points"))
      .def_property_readonly("image", &ImageSensor::image, "last rendered frame")
      .def_property_readonly("settings", &ImageSensor::settings)
      .def_property_readonly("camera", &ImageSensor::camera, "the camera it renders and detects with")
      .def_property_readonly(
          "corners", [](const ImageSensor &sensor) { return visp_active_py::pixelArray(sensor.corners()); },
          "the last frame's detected corners (N x 2, u v pixels); 0 rows when none")
      .def_property_readonly(
          "window", [](const ImageSensor &sensor) { return visp_active_py::windowBounds(sensor.window()); },
          "(u_min, v_min, u_max, v_max) pixels the next frame searches first, None when there is none")
      .def_property_readonly("window_decimation", &ImageSensor::windowDecimation)
      .def_property_readonly("dropped", &ImageSensor::dropped, "the last frame was dropped")
      .def_property_readonly("tracker", &ImageSensor::tracker, py::return_value_policy::reference_internal,
                             "the detection step (TagTracker)")
      .def("scene", &ImageSensor::scene, py::return_value_policy::reference_internal, "the rendered scene")
      .def_property_readonly_static("WINDOW_MARGIN", [](py::object) { return ImageSensor::kWindowMargin; })
      .def_property_readonly_static("FLOOR_VIEWS", [](py::object) { return ImageSensor::kFloorViews; },
                                    "views error_floor averages over")
      .def_property_readonly("frames", &ImageSensor::frames)
      .def_property_readonly("detections", &ImageSensor::detections)
      .def_property_readonly("window_detections", &ImageSensor::windowDetections,
                             "frames in which the tag was found in the predicted window")
      .def_property_readonly("render_seconds", &ImageSensor::renderSeconds)
      .def_property_readonly("detect_seconds", &ImageSensor::detectSeconds);
}
