#include "casters.h"

#include <visp_active/core/CameraSettings.h>

namespace py = pybind11;
using visp_active::CameraSettings;

void bindCameraSettings(py::module_ &m)
{
  auto camera = py::class_<CameraSettings>(m, "CameraSettings", "Image size and intrinsics (pixels), no distortion")
      .def(py::init<>())
      .def_readwrite("width", &CameraSettings::width, "camera.width (pixels)")
      .def_readwrite("height", &CameraSettings::height, "camera.height (pixels)")
      .def_readwrite("px", &CameraSettings::px, "camera.px: focal length in pixels, x")
      .def_readwrite("py", &CameraSettings::py, "camera.py: focal length in pixels, y")
      .def_readwrite("u0", &CameraSettings::u0, "camera.u0: principal point (pixels)")
      .def_readwrite("v0", &CameraSettings::v0, "camera.v0: principal point (pixels)")
      .def("validate", &CameraSettings::validate)
      .def_property_readonly_static("MAX_SIDE", [](py::object) { return CameraSettings::kMaxSide; })
      .def_property_readonly_static("MAX_PIXELS", [](py::object) { return CameraSettings::kMaxPixels; });
  visp_active_py::definePickle<CameraSettings>(camera);
}
