// visp_active._core.bench: the C++ timing kernels of `visp-active bench` (benchmarks/StepBenchmarks.h).
#include "casters.h"

#include <pybind11/stl.h>

#include "StepBenchmarks.h"

namespace py = pybind11;

void bindBenchmarks(py::module_ &m)
{
  auto b = m.def_submodule("bench", "timing kernels of visp-active bench");
  b.def("active_step_seconds", &visp_active::bench::activeStepSeconds, py::arg("scenario"), py::arg("steps"),
        py::arg("repeats"), py::call_guard<py::gil_scoped_release>());
  b.def("visp_ibvs_step_seconds", &visp_active::bench::vispIbvsStepSeconds, py::arg("scenario"), py::arg("steps"),
        py::arg("repeats"), py::call_guard<py::gil_scoped_release>());
  b.def("grid_scenario", &visp_active::bench::gridScenario, py::arg("n"));
}
