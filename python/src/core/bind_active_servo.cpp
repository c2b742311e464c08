#include "casters.h"

#include <visp_active/core/ActiveServo.h>

namespace py = pybind11;
using visp_active::ActiveServo;
using visp_active::ControlLaw;
using visp_active::DepthSource;

void bindActiveServo(py::module_ &m)
{
  py::enum_<ControlLaw>(m, "ControlLaw", "The control law of ActiveServo")
      .value("ACTIVE", ControlLaw::Active, "norm law (4) + active term, alignment, then (3) (case 1)")
      .value("CLASSICAL", ControlLaw::Classical, "the classical law (3) throughout (cases 2, 3, 4)");
  py::enum_<DepthSource>(m, "DepthSource", "Where the inverse depths chi of the interaction matrix come from")
      .value("OBSERVER", DepthSource::Observer, "the observer of eq. (2) (cases 1, 2)")
      .value("CONSTANT", DepthSource::Constant, "chi* at the desired pose (case 3)")
      .value("EXTERNAL", DepthSource::External, "given by the caller, set_true_depths() (case 4)");

  py::enum_<visp_active::ServoStatus>(m, "ServoStatus", "What ActiveServo is doing; every state but OK brakes")
      .value("OK", visp_active::ServoStatus::Ok, "servoing")
      .value("BRAKING", visp_active::ServoStatus::Braking, "no measurement yet: waiting for the first")
      .value("TARGET_LOST", visp_active::ServoStatus::TargetLost,
             "no measurement for tracking.lost_timeout, or none at all for tracking.startup_timeout")
      .value("DIVERGED", visp_active::ServoStatus::Diverged, "an estimate or the command left its bounds");
  m.def("servo_status_name", &visp_active::servoStatusName, py::arg("status"));

  py::class_<ActiveServo>(m, "ActiveServo",
                          "The paper's whole controller, in the manner of vpServo: features and the executed twist "
                          "in, the next velocity command out (see ActiveServo.h)")
      .def(py::init<const vpColVector &, const vpColVector &, ControlLaw, DepthSource,
                    const visp_active::ServoSettings &>(),
           py::arg("s_star"), py::arg("chi_star"), py::arg("law"), py::arg("depth"),
           py::arg("settings") = visp_active::ServoSettings(),
           "s_star: desired features (2N); chi_star: inverse depths at the desired pose (N), needed for "
           "DepthSource.CONSTANT")
      .def_property_readonly("_address", visp_active_py::address<ActiveServo>())
      .def("set_measurement_period", &ActiveServo::setMeasurementPeriod, py::arg("period"),
           "nominal time between measurements (s), 0 when one comes every period")
      .def("set_true_depths", &ActiveServo::setTrueDepths, py::arg("chi"),
           "chi from outside: the depths of DepthSource.EXTERNAL and the truth of the oracle activation")
      .def("set_motion_limits", &ActiveServo::setMotionLimits, py::arg("limits"),
           "the robot's limits at this period (MotionLimits; Robot.motion_limits())")
      .def("update",
           py::overload_cast<const vpColVector &, double, const vpColVector &, double>(&ActiveServo::update),
           py::arg("s"), py::arg("stamp"), py::arg("u"), py::arg("period") = 0.0,
           "one control period with a measurement s exposed at time stamp (<= time after it; earlier when late), "
           "the executed twist u and the time elapsed since the previous update (0: dt); returns the command")
      .def("update", py::overload_cast<const vpColVector &, double>(&ActiveServo::update), py::arg("u"),
           py::arg("period") = 0.0, "one control period without a measurement; returns the command")
      .def("update_at",
           py::overload_cast<double, const vpColVector &, double, const vpColVector &>(&ActiveServo::updateAt),
           py::arg("now"), py::arg("s"), py::arg("stamp"), py::arg("u"),
           "one control period at now on the caller's clock (time.time(), a driver's clock: its first accepted "
           "now is the origin) with a measurement s exposed at stamp on the same clock; returns the command")
      .def("update_at", py::overload_cast<double, const vpColVector &>(&ActiveServo::updateAt), py::arg("now"),
           py::arg("u"), "one control period at now on the caller's clock without a measurement")
      .def_property_readonly("origin", &ActiveServo::origin,
                             "the caller's time of the first period (0 on the servo's own clock)")
      .def_property_readonly("command", &ActiveServo::command, "u_{k+1} = u_k + dt u'_k")
      .def_property_readonly("acceleration", &ActiveServo::acceleration, "u'_k of the last period")
      .def_property_readonly("time", &ActiveServo::time, "time of the last period (s): the sum of the periods, or the caller's now (update_at)")
      .def_property_readonly("status", &ActiveServo::status)
      .def_property_readonly("message", &ActiveServo::message, "why it diverged or lost the target")
      .def_property_readonly("criterion", &ActiveServo::criterion, py::return_value_policy::reference_internal)
      .def_property_readonly("predicted_features", &ActiveServo::predictedFeatures,
                             "the features expected at the next period, s + e' dt")
      .def_property_readonly("periods", &ActiveServo::periods)
      .def_property_readonly("phase", &ActiveServo::phase)
      .def_property_readonly("active", &ActiveServo::active, "the active term was on in the last period")
      .def_property_readonly("activation_indicator", &ActiveServo::activationIndicator)
      .def_property_readonly("sigma_squared", &ActiveServo::sigmaSquared, "mean excitation sigma^2")
      .def_property_readonly("chi_hat", &ActiveServo::chiHat, "inverse depths the laws used (N)")
      .def_property_readonly("features", &ActiveServo::features, "features the laws used, measured or predicted")
      .def_property_readonly("last_measurement", &ActiveServo::lastMeasurement)
      .def_property_readonly("error", &ActiveServo::error, "e = s - s*")
      .def_property_readonly("error_rate", &ActiveServo::errorRate, "e' = L u")
      .def_property_readonly("nu", &ActiveServo::nu, "|e|; NaN before the first measurement")
      .def_property_readonly("desired_features", &ActiveServo::desiredFeatures)
      .def_property_readonly("measured", &ActiveServo::measured)
      .def_property_readonly("braking", &ActiveServo::braking)
      .def_property_readonly("target_lost", &ActiveServo::targetLost)
      .def_property_readonly("lost_time", &ActiveServo::lostTime)
      .def_property_readonly("last_measurement_time", &ActiveServo::lastMeasurementTime)
      .def_property_readonly("switching", &ActiveServo::switching, py::return_value_policy::reference_internal)
      .def_property_readonly("observer", &ActiveServo::observer, py::return_value_policy::reference_internal)
      .def_property_readonly("bounded_periods", &ActiveServo::boundedPeriods,
                             "periods whose command the bounded excitation projected within the bounds")
      .def_property_readonly("excitation_fallbacks", &ActiveServo::excitationFallbacks,
                             "periods of the bounded excitation that fell back on the gradient law")
      .def_property_readonly("orbit", &ActiveServo::orbit, py::return_value_policy::reference_internal)
      .def_property_readonly("projection", &ActiveServo::projection, py::return_value_policy::reference_internal)
      .def_property_readonly("law", &ActiveServo::law)
      .def_property_readonly("depth_source", &ActiveServo::depthSource)
      .def_property_readonly("settings", &ActiveServo::settings);
}
