#include "casters.h"

#include <visp_active/core/MotionLimits.h>

namespace py = pybind11;

void bindMotionLimits(py::module_ &m)
{
  auto limits = py::class_<visp_active::MotionLimits>(
      m, "MotionLimits", "The robot's limits in the camera twist: bounded rates A u, margins m with m' = G u")
      .def(py::init<>())
      .def_readwrite("rates", &visp_active::MotionLimits::rates, "A (m x 6): the rates a twist drives")
      .def_readwrite("rate_bound", &visp_active::MotionLimits::rateBound, "b (m): |A u|_j <= b_j")
      .def_readwrite("margin_rates", &visp_active::MotionLimits::marginRates, "G (p x 6): m' = G u")
      .def_readwrite("margins", &visp_active::MotionLimits::margins, "m (p): distances to the limits")
      .def_readwrite("bands", &visp_active::MotionLimits::bands, "beta (p): moved away from below this margin")
      .def("validate", &visp_active::MotionLimits::validate)
      .def_property_readonly("empty", &visp_active::MotionLimits::empty);
  visp_active_py::definePickle<visp_active::MotionLimits>(limits);
}
