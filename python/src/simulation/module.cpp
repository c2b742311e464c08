// visp_active._simulation (visp_active::simulation): Scenario, the geometric sensor, CaseSimulation.
#include "module.h"

namespace py = pybind11;

void bindScenario(py::module_ &m);
void bindGeometricSensor(py::module_ &m);
void bindCaseMetrics(py::module_ &m);
void bindCaseSimulation(py::module_ &m);

PYBIND11_MODULE(_simulation, m)
{
  m.doc() = "visp_active::simulation: the loop sensor -> ActiveServo -> robot, wired";
  visp_active_py::importModules({"visp_active._core", "visp_active._recording", "visp_active._robots"});
  bindScenario(m);
  bindGeometricSensor(m);
  bindCaseMetrics(m);
  bindCaseSimulation(m);
  visp_active_py::finishModule(m);
}
