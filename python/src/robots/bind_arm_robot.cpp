#include "casters.h"

#include <visp_active/robots/ArmRobot.h>

namespace py = pybind11;
using visp_active::ArmRobot;

void bindArmRobot(py::module_ &m)
{
  py::class_<ArmRobot, visp_active::Robot, std::shared_ptr<ArmRobot>>(
      m, "ArmRobot", "A six-joint arm carrying the camera eye-in-hand (Viper850Robot, Afma6Robot)")
      .def_property_readonly("joint_velocities", &ArmRobot::jointVelocities,
                             "joint velocities of the last command after saturation (rad/s, m/s for a prismatic joint)")
      .def_property_readonly("joint_min", &ArmRobot::jointMin)
      .def_property_readonly("joint_max", &ArmRobot::jointMax)
      .def_property_readonly("joint_speed_limits", &ArmRobot::jointSpeedLimits)
      .def_property_readonly("fMo", &ArmRobot::fMo, "the target's pose in the base frame")
      .def("near_singularity", &ArmRobot::nearSingularity, py::arg("q"),
           "the singularity the configuration q is near ('' if none)")
      .def_property_readonly_static("JOINT_BAND", [](py::object) { return ArmRobot::kJointBand; },
                                    "the fraction of a joint's range within which the servo pushes away");
}
