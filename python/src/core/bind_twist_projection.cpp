#include "casters.h"

#include <visp_active/core/TwistProjection.h>

namespace py = pybind11;
using visp_active::TwistProjection;

void bindTwistProjection(py::module_ &m)
{
  auto projection = py::class_<TwistProjection>(
      m, "TwistProjection",
      "The twist nearest a desired one that keeps the main task and the bounds: one small QP by our primal active-set method (TwistProjection.h)");
  py::enum_<TwistProjection::Outcome>(projection, "Outcome", "what project() did")
      .value("INSIDE", TwistProjection::Outcome::Inside, "the desired twist kept every bound")
      .value("SOLVED", TwistProjection::Outcome::Solved, "the solution, within every bound and the main task")
      .value("FAILED", TwistProjection::Outcome::Failed, "no solution within MAX_ITERATIONS, a singular step, or feasible outside the bounds: x is None");
  projection.def(py::init<>())
      .def_property_readonly("_address", visp_active_py::address<TwistProjection>())
      .def("clear_bounds", &TwistProjection::clearBounds)
      .def(
          "add_bound",
          [](TwistProjection &p, const vpColVector &a, double c) {
            if (a.size() != 6)
              throw py::value_error("add_bound: a bound's row has 6 entries, got " + std::to_string(a.size()));
            p.addBound(a.data, c);
          },
          py::arg("a"), py::arg("c"), "adds the bound a^T x <= c")
      .def_property_readonly("bound_count", &TwistProjection::boundCount)
      .def_property_readonly("bound_rows", &TwistProjection::boundRows, "C (bound_count x 6)")
      .def_property_readonly("bound_limits", &TwistProjection::boundLimits, "c (bound_count)")
      .def(
          "satisfied",
          [](const TwistProjection &p, const vpColVector &x) {
            if (x.size() != 6)
              throw py::value_error("satisfied: a twist has 6 entries, got " + std::to_string(x.size()));
            return p.satisfied(x.data);
          },
          py::arg("x"))
      .def(
          "largest_step",
          [](const TwistProjection &p, const vpColVector &from, const vpColVector &dir, double cap) {
            if (from.size() != 6 || dir.size() != 6)
              throw py::value_error("largest_step: twists have 6 entries");
            return p.largestStep(from.data, dir.data, cap);
          },
          py::arg("from_twist"), py::arg("direction"), py::arg("cap"))
      .def(
          "project",
          [](TwistProjection &p, const vpMatrix &main, const vpColVector &desired,
             const vpColVector &feasible) -> py::tuple {
            vpColVector x(6, 0.0);
            const TwistProjection::Outcome outcome = p.project(main, desired, feasible, x);
            if (outcome == TwistProjection::Outcome::Failed)
              return py::make_tuple(outcome, py::object(py::none()));
            return py::make_tuple(outcome, py::cast(x));
          },
          py::arg("main"), py::arg("desired"), py::arg("feasible"),
          "(outcome, x): the twist nearest desired with main x = main desired and every bound kept; x None when FAILED")
      .def(
          "set_weights",
          [](TwistProjection &p, const vpColVector &w) {
            if (w.size() != 6)
              throw py::value_error("set_weights: 6 weights, got " + std::to_string(w.size()));
            p.setWeights(w.data);
          },
          py::arg("w"), "the diagonal of W: what a departure from the desired twist costs, per component")
      .def_property_readonly("solver_calls", &TwistProjection::solverCalls)
      .def_property_readonly_static("TOLERANCE", [](py::object) { return TwistProjection::kTolerance; })
      .def_property_readonly_static("MAX_ITERATIONS", [](py::object) { return TwistProjection::kMaxIterations; });
}
