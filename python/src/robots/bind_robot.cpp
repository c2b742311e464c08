#include "casters.h"

#include <visp_active/robots/Robot.h>

namespace py = pybind11;
using visp_active::Robot;
using visp_active::RobotKind;
using visp_active::RobotSettings;

void bindRobot(py::module_ &m)
{
  py::register_exception<visp_active::UnreachablePose>(m, "UnreachablePose", PyExc_ValueError);
  py::enum_<RobotKind>(m, "RobotKind", "Which robot carries the camera (robot.kind)")
      .value("FREE_CAMERA", RobotKind::FreeCamera)
      .value("VIPER850", RobotKind::Viper850)
      .value("AFMA6", RobotKind::Afma6);
  m.def("robot_kind_name", &visp_active::robotKindName, py::arg("kind"));
  m.def("robot_kind_from_name", &visp_active::robotKindFromName, py::arg("name"));
  auto robot = py::class_<RobotSettings>(m, "RobotSettings", "Settings of the robot (TOML section [robot])")
      .def(py::init<>())
      .def_readwrite("kind", &RobotSettings::kind, "robot.kind")
      .def_readwrite("max_translation_speed", &RobotSettings::maxTranslationSpeed,
                     "robot.max_translation_speed: the largest |v_i| of the camera twist, m/s, every robot; 0 for none")
      .def_readwrite("max_rotation_speed", &RobotSettings::maxRotationSpeed,
                     "robot.max_rotation_speed: the largest |w_i|, rad/s, every robot; 0 for none")
      .def_property(
          "target", [](const RobotSettings &r) -> py::object { return r.target ? py::cast(*r.target) : py::none(); },
          [](RobotSettings &r, const py::object &fMo) {
            if (fMo.is_none())
              r.target.reset();
            else
              r.target = fMo.cast<vpHomogeneousMatrix>();
          },
          "robot.target: the target's pose in the arm's base frame (4x4), or None for the arm's own")
      .def_property_readonly("target_pose", &RobotSettings::targetPose,
                             "the target's pose in the base frame of the arm of kind: target, or the arm's own")
      .def_readwrite("max_prismatic_speed", &RobotSettings::maxPrismaticSpeed,
                     "robot.max_prismatic_speed: the Afma6's prismatic joint speed limit (m/s)")
      .def_readwrite("joints", &RobotSettings::joints,
                     "initial joint positions (rad; robot.joints_deg in degrees); empty: solved from poses.initial")
      .def_readwrite("max_joint_speed", &RobotSettings::maxJointSpeed,
                     "joint speed limit (rad/s; robot.max_joint_speed_deg in deg/s)")
      .def("validate", &RobotSettings::validate);
  visp_active_py::definePickle<RobotSettings>(robot);
  py::class_<Robot, std::shared_ptr<Robot>>(m, "Robot",
                                            "A robot carrying the camera: a twist in, a camera pose out (vpRobot-like)")
      .def_property_readonly("_address", visp_active_py::address<Robot>())
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("cMo", &Robot::cMo, "camera pose with respect to the target")
      .def("set_velocity", &Robot::setVelocity, py::arg("v"),
           "commands the camera twist (camera frame) for the coming period; the robot applies its limits")
      .def_property_readonly("velocity", &Robot::velocity, "the twist the robot executes after its limits")
      .def_property_readonly("max_translation_speed", &Robot::maxTranslationSpeed,
                             "the per-axis bound of the camera twist's translation (m/s); 0: none")
      .def_property_readonly("max_rotation_speed", &Robot::maxRotationSpeed,
                             "the per-axis bound of its rotation (rad/s); 0: none")
      .def("move", &Robot::move, py::arg("dt"), "moves for dt seconds with velocity")
      .def_property_readonly("joint_positions", &Robot::jointPositions, "rad; empty without joints")
      .def_property_readonly("joint_margins", &Robot::jointMargins, "distance of each joint to its nearest limit, rad")
      .def(
          "motion_limits",
          [](const Robot &r) -> py::object {
            visp_active::MotionLimits limits;
            if (!r.motionLimits(limits))
              return py::none();
            return py::cast(limits);
          },
          "the robot's limits at its configuration for ActiveServo.set_motion_limits; None without any")
      .def_property_readonly("status", &Robot::status, "'ok', 'joint_limit' or 'singularity'")
      .def_property_readonly("message", &Robot::message)
      .def_property_readonly("stopped", &Robot::stopped);
  m.def("make_robot", &visp_active::makeRobot, py::arg("settings"), py::arg("cMo0"),
        "the robot of settings with the camera at pose cMo0 from the target");
}
