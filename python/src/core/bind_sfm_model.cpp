#include "casters.h"

#include <visp_active/core/SfmModel.h>

namespace py = pybind11;
using visp_active::SfmModel;

void bindSfmModel(py::module_ &m)
{
  py::class_<SfmModel>(m, "SfmModel", "SfM model of point features, eq. (1). s = (x1, y1, ...), u = (v, w).")
      .def_property_readonly_static("MAX_POINTS", [](py::object) { return SfmModel::kMaxPoints; },
                                    "the most points a scene, a run or a recording may have")
      .def_static("point_count", &SfmModel::pointCount, py::arg("s"), "N of s = (x1, y1, ..., xN, yN)")
      .def_static("fm", &SfmModel::fm, py::arg("s"), py::arg("u"), "f_m(s, w), size 2N")
      .def_static("omega", &SfmModel::omega, py::arg("s"), py::arg("u"), "Omega(s, v), N x 2N")
      .def_static("fu", &SfmModel::fu, py::arg("s"), py::arg("chi"), py::arg("u"), "f_u(s, chi, u), size N")
      .def_static("s_dot", &SfmModel::sDot, py::arg("s"), py::arg("chi"), py::arg("u"), "f_m + Omega^T chi")
      .def_static("sigma_squared", &SfmModel::sigmaSquared, py::arg("s"), py::arg("u"), "sigma_i^2 = |Omega_i|^2")
      .def_static("mean_sigma_squared", &SfmModel::meanSigmaSquared, py::arg("s"), py::arg("u"))
      .def_static("mean_sigma_squared_gradient", &SfmModel::meanSigmaSquaredGradient, py::arg("s"), py::arg("u"),
                  "gradient of the mean sigma^2 with respect to u (6)");
}
