#include "casters.h"

#include <visp_active/vision/SequenceReplay.h>

namespace py = pybind11;
using visp_active::ReplayLog;
using visp_active::SequenceReplay;
using visp_active_py::samples;

void bindSequenceReplay(py::module_ &m)
{
  py::class_<ReplayLog>(m, "ReplayLog", "What the servo did over a replayed sequence, one row per period (copies)")
      .def_property_readonly("_address", visp_active_py::address<ReplayLog>())
      .def_readonly("point_count", &ReplayLog::pointCount)
      .def_property_readonly("t", [](const ReplayLog &l) { return samples(l.t); })
      .def_property_readonly("period", [](const ReplayLog &l) { return samples(l.period); })
      .def_property_readonly("frame", [](const ReplayLog &l) { return samples(l.frame); })
      .def_property_readonly("phase", [](const ReplayLog &l) { return samples(l.phase); })
      .def_property_readonly("active", [](const ReplayLog &l) { return samples(l.active); })
      .def_property_readonly("indicator", [](const ReplayLog &l) { return samples(l.indicator); })
      .def_property_readonly("sigma_squared", [](const ReplayLog &l) { return samples(l.sigmaSquared); })
      .def_property_readonly("nu", [](const ReplayLog &l) { return samples(l.nu); })
      .def_property_readonly("chi_hat", [](const ReplayLog &l) { return samples(l.chiHat, l.pointCount); })
      .def_property_readonly("chi", [](const ReplayLog &l) { return samples(l.chi, l.pointCount); })
      .def_property_readonly("features", [](const ReplayLog &l) { return samples(l.features, 2 * l.pointCount); })
      .def_property_readonly("command", [](const ReplayLog &l) { return samples(l.command, 6); })
      .def_property_readonly("twist", [](const ReplayLog &l) { return samples(l.twist, 6); })
      .def_readonly("frames_delivered", &ReplayLog::framesDelivered)
      .def_readonly("frames_missed", &ReplayLog::framesMissed)
      .def_readonly("frames_skipped", &ReplayLog::framesSkipped)
      .def_readonly("frames_pending", &ReplayLog::framesPending)
      .def_readonly("status", &ReplayLog::status)
      .def_readonly("message", &ReplayLog::message)
      .def("__len__", &ReplayLog::size);

  py::class_<SequenceReplay>(m, "SequenceReplay", "A recorded sequence through ActiveServo, offline, in open loop")
      .def(py::init<const visp_active::Sequence &, const visp_active::ServoSettings &, visp_active::ControlLaw,
                    visp_active::DepthSource, const visp_active::DetectorSettings &, bool>(),
           py::arg("sequence"), py::arg("settings"), py::arg("law") = visp_active::ControlLaw::Active,
           py::arg("depth") = visp_active::DepthSource::Observer,
           py::arg("detector") = visp_active::DetectorSettings(), py::arg("search_window") = true)
      .def(py::init<const visp_active::Sequence &, visp_active::ControlLaw, visp_active::DepthSource,
                    const visp_active::DetectorSettings &, bool>(),
           py::arg("sequence"), py::arg("law") = visp_active::ControlLaw::Active,
           py::arg("depth") = visp_active::DepthSource::Observer,
           py::arg("detector") = visp_active::DetectorSettings(), py::arg("search_window") = true,
           "with the settings the recording carries (sequence.servo; the defaults without them)")
      .def_property_readonly("_address", visp_active_py::address<SequenceReplay>())
      .def("step", &SequenceReplay::step, "one control period; False once every period is done")
      .def(
          "run_steps",
          [](SequenceReplay &replay, unsigned int n) {
            return visp_active_py::runInChunks(n, [&](unsigned int k) { return replay.runSteps(k); });
          },
          py::arg("n"), "up to n periods (GIL released, Ctrl-C stops it between 10 000); how many ran")
      .def(
          "run",
          [](SequenceReplay &replay) -> const ReplayLog & {
            visp_active_py::runInChunks(replay.sequence().periodCount(),
                                        [&](unsigned int k) { return replay.runSteps(k); });
            return replay.log();
          },
          py::return_value_policy::reference_internal, "replays to the end (GIL released); the log")
      .def_property_readonly("log", &SequenceReplay::log, py::return_value_policy::reference_internal)
      .def_property_readonly("sequence", &SequenceReplay::sequence)
      .def_property_readonly("servo", &SequenceReplay::servo, py::return_value_policy::reference_internal)
      .def_property_readonly("tracker", &SequenceReplay::tracker, py::return_value_policy::reference_internal)
      .def_property_readonly("period_index", &SequenceReplay::periodIndex, "the next period (twists.csv row - 1)");
}
