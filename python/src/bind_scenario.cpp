#include "casters.h"

#include <visp_active/Scenario.h>

namespace py = pybind11;
using visp_active::Scenario;

void bindScenario(py::module_ &m)
{
  py::class_<Scenario>(m, "Scenario", "Target, poses, gains and integration settings; defaults: the paper's")
      .def(py::init<>())
      .def_readwrite("points", &Scenario::points, "N x 3 object-frame points (m)")
      .def_readwrite("cdMo", &Scenario::cdMo, "desired pose (4x4)")
      .def_readwrite("cMo", &Scenario::cMo, "initial pose (4x4)")
      .def_readwrite("chi_hat0", &Scenario::chiHat0)
      .def_readwrite("alpha", &Scenario::alpha)
      .def_readwrite("d", &Scenario::d)
      .def_readwrite("kp", &Scenario::kp)
      .def_readwrite("kv", &Scenario::kv)
      .def_readwrite("k", &Scenario::k)
      .def_readwrite("gamma", &Scenario::gamma)
      .def_readwrite("k_sigma", &Scenario::kSigma)
      .def_readwrite("k_d", &Scenario::kd)
      .def_readwrite("activation", &Scenario::activation)
      .def_readwrite("activation_threshold", &Scenario::activationThreshold)
      .def_readwrite("nu_switch", &Scenario::nuSwitch)
      .def_readwrite("align_ratio", &Scenario::alignRatio)
      .def_readwrite("nu_floor", &Scenario::nuFloor)
      .def_readwrite("k_align", &Scenario::kAlign)
      .def_readwrite("align_when_inactive", &Scenario::alignWhenInactive)
      .def_readwrite("lost_timeout", &Scenario::lostTimeout)
      .def_readwrite("brake_rate", &Scenario::brakeRate)
      .def_readwrite("dt", &Scenario::dt)
      .def_readwrite("duration", &Scenario::duration)
      .def_property_readonly("point_count", &Scenario::pointCount)
      .def_static("pose_from_degrees", &Scenario::poseFromDegrees, py::arg("tx"), py::arg("ty"), py::arg("tz"),
                  py::arg("rx"), py::arg("ry"), py::arg("rz"), "4x4 pose from metres and theta-u degrees")
      .def_static("pose_to_degrees", &Scenario::poseToDegrees, py::arg("M"),
                  "(tx, ty, tz, rx, ry, rz) in metres and theta-u degrees")
      .def(
          "project",
          [](const Scenario &sc, const vpHomogeneousMatrix &cMo) {
            vpColVector s, chi;
            const int behind = sc.project(cMo, s, chi);
            if (behind >= 0)
              throw py::value_error("point " + std::to_string(behind) + " is behind the camera (Z <= 0)");
            return py::make_tuple(s, chi);
          },
          py::arg("cMo"), "exact projection: (s, chi)")
      .def("validate", &Scenario::validate)
      .def("copy", [](const Scenario &sc) { return Scenario(sc); });
}
