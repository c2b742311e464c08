#include "casters.h"

#include <visp_active/vision/TagTracker.h>

namespace py = pybind11;
using visp_active::DetectorSettings;
using visp_active::TagTracker;

void bindTagTracker(py::module_ &m)
{
  py::class_<TagTracker>(m, "TagTracker",
                         "The tag detector searching each frame first where the controller predicts the corners")
      .def(py::init([](double px, double py_, double u0, double v0, const DetectorSettings &settings,
                       bool searchWindow) {
             return TagTracker(vpCameraParameters(px, py_, u0, v0), settings, searchWindow);
           }),
           py::arg("px"), py::arg("py"), py::arg("u0"), py::arg("v0"), py::arg("settings") = DetectorSettings(),
           py::arg("search_window") = true)
      .def_property_readonly("_address", visp_active_py::address<TagTracker>())
      .def("predict", &TagTracker::predict, py::arg("s"), "the window of the next frame from predicted features (8)")
      .def(
          "track",
          [](TagTracker &tracker, const vpImage<unsigned char> &I) -> py::object {
            vpColVector s;
            if (!tracker.track(I, s))
              return py::none();
            return py::cast(s);
          },
          py::arg("image"), "the features (8, normalized) found in the image, None when the tag is not there")
      .def("drop", &TagTracker::drop, "the next frame is lost: the prediction is consumed")
      .def_property_readonly(
          "corners", [](const TagTracker &t) { return visp_active_py::pixelArray(t.corners()); },
          "the last frame's corners (N x 2, u v pixels); 0 rows when none")
      .def_property_readonly(
          "window", [](const TagTracker &t) { return visp_active_py::windowBounds(t.window()); },
          "(u_min, v_min, u_max, v_max) pixels the next frame searches first, None when there is none")
      .def_property_readonly("window_decimation", &TagTracker::windowDecimation)
      .def_property_readonly("search_window", &TagTracker::searchWindow)
      .def_property_readonly("frames", &TagTracker::frames)
      .def_property_readonly("detections", &TagTracker::detections)
      .def_property_readonly("window_detections", &TagTracker::windowDetections)
      .def_property_readonly("detect_seconds", &TagTracker::detectSeconds)
      .def_property_readonly_static("WINDOW_MARGIN", [](py::object) { return TagTracker::kWindowMargin; });
}
