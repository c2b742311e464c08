#include "casters.h"

#include <visp_active/robots/Viper850Robot.h>

namespace py = pybind11;
using visp_active::Viper850Robot;

void bindViper850Robot(py::module_ &m)
{
  py::class_<Viper850Robot, visp_active::Robot, std::shared_ptr<Viper850Robot>>(
      m, "Viper850Robot",
      "ViSP's Viper 850 (vpViper850) with the camera eye-in-hand, joints integrated in the loop's own step")
      .def(py::init<const vpColVector &, const vpHomogeneousMatrix &, double>(), py::arg("q0"), py::arg("fMo"),
           py::arg("max_joint_speed"), "q0: initial joints (rad); fMo: the target in the base frame; rad/s")
      .def_static("home_joints", &Viper850Robot::homeJoints, "joints at which the default desired pose is reached")
      .def_static("camera_pose_at", &Viper850Robot::cameraPoseAt, py::arg("q"), "forward kinematics fMc(q)")
      .def_static("solve_joints", &Viper850Robot::solveJoints, py::arg("fMo"), py::arg("cMo"), py::arg("guess"),
                  "inverse kinematics: the solution nearest to guess")
      .def_property_readonly("joint_velocities", &Viper850Robot::jointVelocities)
      .def_property_readonly("joint_min", &Viper850Robot::jointMin)
      .def_property_readonly("joint_max", &Viper850Robot::jointMax)
      .def_property_readonly("max_joint_speed", &Viper850Robot::maxJointSpeed)
      .def_property_readonly("fMo", &Viper850Robot::fMo)
      .def_property_readonly_static("JOINT_BAND", [](py::object) { return Viper850Robot::kJointBand; },
                                    "rad: within this of a joint limit the servo pushes away");
}
