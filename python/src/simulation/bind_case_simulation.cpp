#include "casters.h"

#include <visp_active/simulation/CaseSimulation.h>

namespace py = pybind11;
using visp_active::Case;
using visp_active::CaseLog;
using visp_active::CaseSimulation;
using visp_active_py::samples;

void bindCaseSimulation(py::module_ &m)
{
  py::enum_<Case>(m, "Case")
      .value("ACTIVE", Case::Active)
      .value("OBSERVER", Case::Observer)
      .value("CONSTANT", Case::Constant)
      .value("TRUTH", Case::Truth);
  m.def("case_name", &visp_active::caseName, py::arg("case"));
  m.def("case_law", &visp_active::caseLaw, py::arg("case"));
  m.def("case_depth_source", &visp_active::caseDepthSource, py::arg("case"));

  py::class_<CaseLog>(m, "CaseLog", "Time histories of one run, one row per control step (copies as numpy)")
      .def_property_readonly("_address", visp_active_py::address<CaseLog>())
      .def_readonly("point_count", &CaseLog::pointCount)
      .def_property_readonly("t", [](const CaseLog &l) { return samples(l.t); })
      .def_property_readonly("nu", [](const CaseLog &l) { return samples(l.nu); })
      .def_property_readonly("nu_true", [](const CaseLog &l) { return samples(l.nuTrue); })
      .def_property_readonly("frame", [](const CaseLog &l) { return samples(l.frame); })
      .def_property_readonly("s_true", [](const CaseLog &l) { return samples(l.sTrue, 2 * l.pointCount); })
      .def_property_readonly("z_norm", [](const CaseLog &l) { return samples(l.zNorm); })
      .def_property_readonly("phase", [](const CaseLog &l) { return samples(l.phase); })
      .def_property_readonly("active", [](const CaseLog &l) { return samples(l.active); })
      .def_property_readonly("indicator", [](const CaseLog &l) { return samples(l.indicator); })
      .def_property_readonly("u", [](const CaseLog &l) { return samples(l.u, 6); })
      .def_property_readonly("s", [](const CaseLog &l) { return samples(l.s, 2 * l.pointCount); })
      .def_property_readonly("chi", [](const CaseLog &l) { return samples(l.chi, l.pointCount); })
      .def_property_readonly("chi_hat", [](const CaseLog &l) { return samples(l.chiHat, l.pointCount); })
      .def_property_readonly("pose", [](const CaseLog &l) { return samples(l.pose, 6); })
      .def_property_readonly("joints", [](const CaseLog &l) { return samples(l.joints, 6); })
      .def_property_readonly("joint_margins", [](const CaseLog &l) { return samples(l.jointMargins, 6); })
      .def_readonly("min_joint_margin", &CaseLog::minJointMargin)
      .def_readonly("min_margin_joint", &CaseLog::minMarginJoint)
      .def_readonly("robot", &CaseLog::robot)
      .def_readonly("metrics", &CaseLog::metrics)
      .def_readonly("status", &CaseLog::status)
      .def_readonly("message", &CaseLog::message)
      .def_readonly("t_switch", &CaseLog::tSwitch)
      .def_readonly("t_classical", &CaseLog::tClassical)
      .def_readonly("alignment_forced", &CaseLog::alignmentForced)
      .def_readonly("t_lost", &CaseLog::tLost)
      .def("__len__", &CaseLog::size);

  py::class_<CaseSimulation>(m, "CaseSimulation",
                              "One case of the experiment as sensor -> ActiveServo -> robot, the loop in C++")
      .def(py::init<const visp_active::Scenario &, Case, std::shared_ptr<visp_active::FeatureSensor>,
                    std::shared_ptr<visp_active::Robot>, std::shared_ptr<visp_active::SequenceRecorder>>(),
           py::arg("scenario"), py::arg("case"), py::arg("sensor") = nullptr, py::arg("robot") = nullptr,
           py::arg("recorder") = nullptr,
           "sensor -> ActiveServo -> robot; defaults: exact projection, the scenario's robot; a recorder "
           "(SequenceRecorder) records the run")
      .def_property_readonly("_address", visp_active_py::address<CaseSimulation>())
      .def("step", &CaseSimulation::step, "one control step; False once ended")
      .def(
          "run_steps",
          [](CaseSimulation &sim, unsigned int n) {
            return visp_active_py::runInChunks(n, [&](unsigned int k) { return sim.runSteps(k); },
                                               CaseSimulation::kStepsBetweenChecks) == n;
          },
          py::arg("n"),
          "up to n steps (GIL released; one thread at a time per simulation, sensor and robot); False once ended")
      .def(
          "run",
          [](CaseSimulation &sim) -> const CaseLog & {
            bool ended;
            {
              py::gil_scoped_release release;
              ended = sim.run([] {
                py::gil_scoped_acquire gil;
                return PyErr_CheckSignals() == 0;
              });
            }
            if (!ended) // a signal handler raised (KeyboardInterrupt): the run stopped there, resumable
              throw py::error_already_set();
            return sim.log();
          },
          py::return_value_policy::reference_internal,
          "run to the end (GIL released; one thread at a time per simulation, sensor and robot); the "
          "interpreter's signals are checked every 10 000 steps, so Ctrl-C stops it")
      .def_property_readonly("log", &CaseSimulation::log, py::return_value_policy::reference_internal)
      .def_property_readonly("scenario", &CaseSimulation::scenario)
      .def_property_readonly("case_id", &CaseSimulation::caseId)
      .def_property_readonly("desired_features", &CaseSimulation::desiredFeatures)
      .def_property_readonly("pose", &CaseSimulation::pose)
      .def_property_readonly("twist", &CaseSimulation::twist)
      .def_property_readonly("step_count", &CaseSimulation::stepCount)
      .def_property_readonly("time", &CaseSimulation::time, "the clock: the sum of the periods run (s)")
      .def_property_readonly_static("STEPS_BETWEEN_CHECKS", [](py::object) { return CaseSimulation::kStepsBetweenChecks; },
                                    "run() checks the interpreter's signals this often")
      .def_property_readonly("sensor", &CaseSimulation::sensor)
      .def_property_readonly("servo", &CaseSimulation::servo, py::return_value_policy::reference_internal)
      .def_property_readonly("robot", &CaseSimulation::robot)
      .def_property_readonly("recorder", &CaseSimulation::recorder);
}
