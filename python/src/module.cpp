// The compiled core of visp_active: one binding file per C++ class, mirroring it one to one.
#include <pybind11/pybind11.h>

#include <cstdint>

#include <visp_active/ExclusiveUse.h>

namespace py = pybind11;

void bindSfmModel(py::module_ &m);
void bindInteractionMatrix(py::module_ &m);
void bindObserver(py::module_ &m);
void bindSecondOrderIbvs(py::module_ &m);
void bindNormTask(py::module_ &m);
void bindAlignmentTask(py::module_ &m);
void bindActiveCost(py::module_ &m);
void bindActivationCriterion(py::module_ &m);
void bindSwitchingPhases(py::module_ &m);
void bindServoSettings(py::module_ &m);
void bindRobot(py::module_ &m);
void bindFreeCamera(py::module_ &m);
void bindViper850Robot(py::module_ &m);
void bindScenario(py::module_ &m);
void bindActiveServo(py::module_ &m);
void bindTagScene(py::module_ &m);
void bindTagDetector(py::module_ &m);
void bindFeatureSensor(py::module_ &m);
void bindCaseMetrics(py::module_ &m);
void bindCaseSimulation(py::module_ &m);
void bindBenchmarks(py::module_ &m);

PYBIND11_MODULE(_core, m)
{
  m.doc() = "IBVS coupled with active structure from motion (Spica, Robuffo Giordano, Chaumette), on ViSP";
  bindSfmModel(m);
  bindInteractionMatrix(m);
  bindObserver(m);
  bindSecondOrderIbvs(m);
  bindNormTask(m);
  bindAlignmentTask(m);
  bindActiveCost(m);
  bindActivationCriterion(m);
  bindSwitchingPhases(m);
  bindServoSettings(m);
  bindRobot(m);
  bindFreeCamera(m);
  bindViper850Robot(m);
  bindScenario(m);
  bindActiveServo(m);
  bindTagScene(m);
  bindTagDetector(m);
  bindFeatureSensor(m);
  bindCaseMetrics(m);
  bindCaseSimulation(m);
  bindBenchmarks(m);
  m.def(
      "_in_use_elsewhere",
      [](std::uintptr_t address) { return visp_active::ExclusiveUse::inUseElsewhere(reinterpret_cast<const void *>(address)); },
      py::arg("address"), "whether another thread is running the object at this address (visp_active._threads)");
}
