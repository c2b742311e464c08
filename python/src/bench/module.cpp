// visp_active._bench: the C++ timing kernels of `visp-active bench` (benchmarks/micro/StepBenchmarks.h).
#include "module.h"

#include <pybind11/stl.h>

#include "StepBenchmarks.h"

namespace py = pybind11;

PYBIND11_MODULE(_bench, m)
{
  m.doc() = "timing kernels of visp-active bench";
  visp_active_py::importModules({"visp_active._simulation"});
  m.def("active_step_seconds", &visp_active::bench::activeStepSeconds, py::arg("scenario"), py::arg("steps"),
        py::arg("repeats"), py::call_guard<py::gil_scoped_release>());
  m.def("visp_ibvs_step_seconds", &visp_active::bench::vispIbvsStepSeconds, py::arg("scenario"), py::arg("steps"),
        py::arg("repeats"), py::call_guard<py::gil_scoped_release>());
  m.def("bounded_period_seconds", &visp_active::bench::boundedPeriodSeconds, py::arg("scenario"), py::arg("steps"),
        py::arg("repeats"), py::call_guard<py::gil_scoped_release>());
  m.def("grid_scenario", &visp_active::bench::gridScenario, py::arg("n"));
}
