#include "casters.h"

#include <visp_active/vision/TagScene.h>

namespace py = pybind11;
using visp_active::CameraSettings;
using visp_active::ImageFaults;
using visp_active::TagScene;

void bindTagScene(py::module_ &m)
{
  auto faults = py::class_<ImageFaults>(m, "ImageFaults", "Gaussian noise (grey levels) and blur (pixels), seeded")
      .def(py::init<>())
      .def_readwrite("noise_sigma", &ImageFaults::noiseSigma)
      .def_readwrite("blur_sigma", &ImageFaults::blurSigma)
      .def_readwrite("seed", &ImageFaults::seed)
      .def("validate", py::overload_cast<>(&ImageFaults::validate, py::const_))
      .def("validate", py::overload_cast<const CameraSettings &>(&ImageFaults::validate, py::const_), py::arg("camera"),
           "also refuses a blur kernel larger than the camera's image");
  faults.def_property_readonly_static("MIN_BLUR_SIGMA", [](py::object) { return ImageFaults::kMinBlurSigma; },
                                      "a smaller blur renders nothing a camera would see: refused");
  visp_active_py::definePickle<ImageFaults>(faults);
  py::class_<TagScene>(m, "TagScene", "the AprilTag texture on the target plane, rendered as a homography warp")
      .def(py::init<const std::string &, double, const CameraSettings &, const ImageFaults &>(), py::arg("texture"),
           py::arg("tag_size"), py::arg("camera"), py::arg("faults") = ImageFaults())
      .def(
          "render",
          [](TagScene &scene, const vpHomogeneousMatrix &cMo) {
            vpImage<unsigned char> I;
            scene.render(cMo, I);
            return I;
          },
          py::arg("cMo"), "grey image (height x width, uint8) seen from pose cMo")
      .def_property_readonly("tag_corners", &TagScene::tagCorners, "the black square's corners in the object frame (4 x 3)")
      .def_property_readonly("camera", &TagScene::camera)
      .def_property_readonly_static("BACKGROUND", [](py::object) { return TagScene::kBackground; },
                                    "grey level of the background")
      .def_property_readonly_static("TEXTURE_CELLS", [](py::object) { return TagScene::kTextureCells; })
      .def_property_readonly_static("TAG_CELLS", [](py::object) { return TagScene::kTagCells; })
      .def_property_readonly("tag_size", &TagScene::tagSize);
}
