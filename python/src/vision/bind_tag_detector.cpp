#include "casters.h"

#include <visp_active/vision/TagDetector.h>

namespace py = pybind11;
using visp_active::DetectorSettings;
using visp_active::TagDetector;

void bindTagDetector(py::module_ &m)
{
  auto detector = py::class_<DetectorSettings>(m, "DetectorSettings", "vpDetectorAprilTag options")
      .def(py::init<>())
      .def_readwrite("decimation", &DetectorSettings::decimation)
      .def_readwrite("threads", &DetectorSettings::threads)
      .def_property_readonly_static("MAX_THREADS", [](py::object) { return DetectorSettings::kMaxThreads; })
      .def("validate", &DetectorSettings::validate);
  visp_active_py::definePickle<DetectorSettings>(detector);
  py::class_<TagDetector>(m, "TagDetector", "AprilTag 36h11 id 0 corners as normalized features")
      .def(py::init([](double px, double py_, double u0, double v0, const DetectorSettings &settings) {
             return TagDetector(vpCameraParameters(px, py_, u0, v0), settings);
           }),
           py::arg("px"), py::arg("py"), py::arg("u0"), py::arg("v0"), py::arg("settings") = DetectorSettings())
      .def(
          "detect",
          [](TagDetector &det, const vpImage<unsigned char> &I, py::object window, double decimation) -> py::object {
            vpColVector s;
            std::vector<vpImagePoint> corners;
            bool found;
            if (window.is_none()) {
              found = det.detect(I, s, corners);
            } else {
              const auto bounds = window.cast<py::sequence>();
              if (bounds.size() != 4)
                throw py::value_error("TagDetector.detect: window must be (u_min, v_min, u_max, v_max)");
              double w[4];
              for (size_t k = 0; k < 4; ++k)
                w[k] = bounds[k].cast<double>();
              found = det.detect(I, vpRect(vpImagePoint(w[1], w[0]), vpImagePoint(w[3], w[2])), decimation, s, corners);
            }
            if (!found)
              return py::none();
            return py::make_tuple(s, visp_active_py::pixelArray(corners));
          },
          py::arg("image"), py::arg("window") = py::none(), py::arg("decimation") = 1.0,
          "(s, corners (4 x 2, u v pixels)) or None when the tag is not found, or the image is too small for the "
          "detector; window = (u_min, v_min, u_max, v_max) pixels searches that crop only, at that decimation; "
          "ValueError for an image side over MAX_IMAGE_SIDE")
      .def_static("min_image_side", &TagDetector::minImageSide, py::arg("decimation"),
                  "shortest image side the detector takes at a decimation")
      .def_static("decimation_for", &TagDetector::decimationFor, py::arg("cell_pixels"),
                  "decimation that keeps the corners' accuracy for tag cells this wide")
      .def_property_readonly_static("MAX_IMAGE_SIDE", [](py::object) { return TagDetector::kMaxImageSide; })
      .def_property_readonly_static("MIN_DECIMATED_CELL", [](py::object) { return TagDetector::kMinDecimatedCell; })
      .def_property_readonly_static("MAX_DECIMATION", [](py::object) { return TagDetector::kMaxDecimation; })
      .def_property_readonly_static(
          "CORNER_ORDER",
          [](py::object) {
            return py::make_tuple(TagDetector::kCornerOrder[0], TagDetector::kCornerOrder[1],
                                  TagDetector::kCornerOrder[2], TagDetector::kCornerOrder[3]);
          },
          "the detector's corner k is the target's point CORNER_ORDER[k]");
}
