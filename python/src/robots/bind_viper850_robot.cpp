#include "casters.h"

#include <visp_active/robots/Viper850Robot.h>

namespace py = pybind11;
using visp_active::Viper850Robot;

void bindViper850Robot(py::module_ &m)
{
  py::class_<Viper850Robot, visp_active::ArmRobot, std::shared_ptr<Viper850Robot>>(
      m, "Viper850Robot",
      "ViSP's Viper 850 (vpViper850) with the camera eye-in-hand, joints integrated in the loop's own step")
      .def(py::init<const vpColVector &, const vpHomogeneousMatrix &, double, double, double>(), py::arg("q0"),
           py::arg("fMo"), py::arg("max_joint_speed"), py::arg("max_translation_speed") = 0.0,
           py::arg("max_rotation_speed") = 0.0,
           "q0: initial joints (rad); fMo: the target in the base frame; rad/s; the per-axis bounds of the "
           "camera twist (m/s, rad/s; 0: none)")
      .def_static("home_joints", &Viper850Robot::homeJoints, "joints at which the default desired pose is reached")
      .def_static("camera_pose_at", &Viper850Robot::cameraPoseAt, py::arg("q"), "forward kinematics fMc(q)")
      .def_static("default_target", &Viper850Robot::defaultTarget, "where the target sits by default (robot.target [])")
      .def_static("solve_joints", &Viper850Robot::solveJoints, py::arg("fMo"), py::arg("cMo"), py::arg("guess"),
                  "inverse kinematics: the solution nearest to guess")
      .def_property_readonly("max_joint_speed", &Viper850Robot::maxJointSpeed);
}
