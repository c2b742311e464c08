#include "casters.h"

#include <visp_active/core/Observer.h>

namespace py = pybind11;
using visp_active::Observer;

void bindObserver(py::module_ &m)
{
  py::class_<Observer>(m, "Observer", "Active-SfM observer of the inverse depths, eq. (2)")
      .def(py::init<double, double>(), py::arg("alpha"), py::arg("d"))
      .def_property_readonly("_address", visp_active_py::address<Observer>())
      .def("initialize", &Observer::initialize, py::arg("s_hat0"), py::arg("chi_hat0"))
      .def("compute_derivatives", &Observer::computeDerivatives, py::arg("s"), py::arg("u"),
           "a measurement s at this step: eq. (2) at (s, u), applied by integrate()")
      .def("predict", &Observer::predict, py::arg("u"), "no measurement at this step: the model alone (xi = 0)")
      .def("correct", &Observer::correct, py::arg("s"), py::arg("u"), py::arg("interval"),
           "a measurement closing an interval (s) since the previous one: the exact discrete correction, now")
      .def("reset_predicted_error", &Observer::resetPredictedError)
      .def("integrate", &Observer::integrate, py::arg("dt"), "explicit Euler step")
      .def("gain", &Observer::gain, py::arg("i"), "2x2 gain H_i")
      .def_property_readonly("alpha", &Observer::alpha)
      .def_property_readonly("d", &Observer::d)
      .def_property_readonly("point_count", &Observer::pointCount)
      .def_property_readonly("s_hat", &Observer::sHat)
      .def_property_readonly("chi_hat", &Observer::chiHat)
      .def_property_readonly("xi", &Observer::xi)
      .def_property_readonly("sigma_squared", &Observer::sigmaSquared)
      .def_property_readonly("s_hat_dot", &Observer::sHatDot)
      .def_property_readonly("chi_hat_dot", &Observer::chiHatDot)
      .def_property_readonly("chi_hat_model_dot", &Observer::chiHatModelDot)
      .def_property_readonly("predicted_error", &Observer::predictedError,
                             "fraction of the error at the last reset left now, by the linearised error dynamics");
}
