#include "casters.h"

#include <visp_active/simulation/Scenario.h>

namespace py = pybind11;
using visp_active::Scenario;

void bindScenario(py::module_ &m)
{
  auto scenario = py::class_<Scenario, visp_active::ServoSettings>(m, "Scenario",
                                                  "Target, poses, robot and duration, plus the ServoSettings of its "
                                                  "controller (defaults: data/paper.toml)")
      .def(py::init<>())
      .def_readwrite("points", &Scenario::points, "N x 3 object-frame points (m)")
      .def_readwrite("cdMo", &Scenario::cdMo, "desired pose (4x4)")
      .def_readwrite("cMo", &Scenario::cMo, "initial pose (4x4)")
      .def_readwrite("duration", &Scenario::duration, "simulation.duration (s)")
      .def_readwrite("robot", &Scenario::robot, "robot.*: the robot carrying the camera")
      .def_readwrite("record_every", &Scenario::recordEvery,
                     "simulation.record_every: keep the time series every this many steps (0: metrics only)")
      .def_readwrite("early_stop", &Scenario::earlyStop, "simulation.early_stop: end a run once converged")
      .def_readwrite("stop_tolerance", &Scenario::stopTolerance, "simulation.stop_tolerance: nu <= this nu0")
      .def_readwrite("stop_speed", &Scenario::stopSpeed, "simulation.stop_speed: and |u| <= this")
      .def_readwrite("stop_hold", &Scenario::stopHold, "simulation.stop_hold: for this long (s)")
      .def_readwrite("converged_tolerance", &Scenario::convergedTolerance,
                     "simulation.converged_tolerance: converged when nu_final <= this nu0")
      .def_readwrite("period_jitter", &Scenario::periodJitter,
                     "simulation.period_jitter: each period drawn in [(1 - j) dt, (1 + j) dt]; 0: every period dt")
      .def_readwrite("camera_latency", &Scenario::cameraLatency,
                     "camera.latency (s): from a frame's exposure to its arrival at the servo; 0: on time")
      .def_readwrite("geometric_rate", &Scenario::geometricRate,
                     "camera.geometric_rate: frames/s of a geometric run's exact features; 0: every control period")
      .def_readwrite("simulation_seed", &Scenario::simulationSeed, "simulation.seed: of the period jitter's draws")
      .def_readwrite("displacement", &Scenario::displacement,
                     "target.displacement: at displacement_time the target moves by this (m, object frame)")
      .def_readwrite("displacement_time", &Scenario::displacementTime,
                     "target.displacement_time (s); NaN: the target never moves")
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
      .def("displaced_at", &Scenario::displacedAt, py::arg("t"), "whether the target has moved at time t")
      .def("seen_from", py::overload_cast<const vpHomogeneousMatrix &, double>(&Scenario::seenFrom, py::const_),
           py::arg("cMo"), py::arg("t"), "the pose of the (possibly displaced) target from camera pose cMo at time t")
      .def_property_readonly_static("MAX_STEPS", [](py::object) { return Scenario::kMaxSteps; })
      .def_property_readonly_static("MAX_RECORD_BYTES", [](py::object) { return Scenario::kMaxRecordBytes; })
      .def_property_readonly_static("MAX_POINTS", [](py::object) { return Scenario::kMaxPoints; })
      .def("validate", &Scenario::validate)
      .def("copy", [](const Scenario &sc) { return Scenario(sc); });
  visp_active_py::definePickle<Scenario>(scenario);
}
