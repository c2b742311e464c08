#include "casters.h"

#include <visp_active/robots/Afma6Robot.h>

namespace py = pybind11;
using visp_active::Afma6Robot;

void bindAfma6Robot(py::module_ &m)
{
  py::class_<Afma6Robot, visp_active::ArmRobot, std::shared_ptr<Afma6Robot>>(
      m, "Afma6Robot", "ViSP's Afma6 gantry (vpAfma6) with the camera eye-in-hand, joints integrated in the loop's own step")
      .def(py::init<const vpColVector &, const vpHomogeneousMatrix &, double, double, double, double>(), py::arg("q0"),
           py::arg("fMo"), py::arg("max_prismatic_speed"), py::arg("max_joint_speed"),
           py::arg("max_translation_speed") = 0.0, py::arg("max_rotation_speed") = 0.0,
           "q0: initial joints (x, y, z in m, then rad); fMo: the target in the base frame; m/s and rad/s; the "
           "per-axis bounds of the camera twist (0: none)")
      .def_static("home_joints", &Afma6Robot::homeJoints, "joints near which inverse kinematics picks its solution")
      .def_static("camera_pose_at", &Afma6Robot::cameraPoseAt, py::arg("q"), "forward kinematics fMc(q)")
      .def_static("default_target", &Afma6Robot::defaultTarget, "where the target sits by default (robot.target [])")
      .def_static("solve_joints", &Afma6Robot::solveJoints, py::arg("fMo"), py::arg("cMo"), py::arg("guess"),
                  "inverse kinematics: the solution nearest to guess")
      .def_property_readonly("max_prismatic_speed", &Afma6Robot::maxPrismaticSpeed)
      .def_property_readonly("max_joint_speed", &Afma6Robot::maxJointSpeed);
}
