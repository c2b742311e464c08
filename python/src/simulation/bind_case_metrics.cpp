#include "casters.h"

#include <visp_active/simulation/CaseMetrics.h>

namespace py = pybind11;
using visp_active::CaseMetrics;

void bindCaseMetrics(py::module_ &m)
{
  py::class_<CaseMetrics>(m, "CaseMetrics",
                          "The figures of one case (metrics.json), accumulated at each step; NaN: never / not available")
      .def_readonly("nu0", &CaseMetrics::nu0)
      .def_readonly("nu_final", &CaseMetrics::nuFinal)
      .def_readonly("nu_true_final", &CaseMetrics::nuTrueFinal)
      .def_readonly("t_nu_1pct", &CaseMetrics::tNu1pct)
      .def_readonly("t_nu_reached", &CaseMetrics::tNuReached,
                    "first time nu < max(1 % of nu0, FLOOR_BAND nu_floor): t_nu_1pct when the floor lies below")
      .def_readonly("z0", &CaseMetrics::z0)
      .def_readonly("z_final", &CaseMetrics::zFinal)
      .def_readonly("t_z_10pct", &CaseMetrics::tZ10pct)
      .def_readonly("t_z_20pct", &CaseMetrics::tZ20pct)
      .def_readonly("z_3s", &CaseMetrics::z3s)
      .def_readonly("t_active_end", &CaseMetrics::tActiveEnd)
      .def_readonly("v_max", &CaseMetrics::vMax)
      .def_readonly("w_max", &CaseMetrics::wMax)
      .def_readonly("t_end", &CaseMetrics::tEnd)
      .def_readonly("nu_decay_rate", &CaseMetrics::nuDecayRate)
      .def_readonly("early_stop", &CaseMetrics::earlyStop)
      .def_readonly("converged", &CaseMetrics::converged)
      .def_readonly("nu_monotone_after_norm", &CaseMetrics::nuMonotoneAfterNorm)
      .def_readonly("bounded_periods", &CaseMetrics::boundedPeriods,
                    "periods whose command the bounded excitation projected within the bounds")
      .def_readonly("excitation_fallbacks", &CaseMetrics::excitationFallbacks,
                    "periods of the bounded excitation that fell back on the gradient law")
      .def_readonly("nu_rise_after_norm", &CaseMetrics::nuRiseAfterNorm,
                    "after the norm phase, the largest rise of nu above its lowest value since (0: monotone)")
      .def_readonly("nu_floor", &CaseMetrics::nuFloor,
                    "the sensor's floor on nu near the goal (0 for exact features, NaN when unknown)")
      .def_readonly("samples", &CaseMetrics::samples)
      .def_property_readonly_static("DECAY_WINDOW", [](py::object) { return CaseMetrics::kDecayWindow; },
                                    "seconds over which nu_decay_rate is fitted")
      .def_property_readonly_static("FLOOR_BAND", [](py::object) { return CaseMetrics::kFloorBand; },
                                    "nu within this many nu_floor is at the floor");
}
