// visp_active._robots (visp_active::robots): the Robot interface, FreeCamera, the arms.
#include "module.h"

namespace py = pybind11;

void bindRobot(py::module_ &m);
void bindFreeCamera(py::module_ &m);
void bindArmRobot(py::module_ &m);
void bindViper850Robot(py::module_ &m);
void bindAfma6Robot(py::module_ &m);

PYBIND11_MODULE(_robots, m)
{
  m.doc() = "visp_active::robots: the robots that carry the camera";
  visp_active_py::importModules({"visp_active._core"});
  bindRobot(m);
  bindFreeCamera(m);
  bindArmRobot(m);
  bindViper850Robot(m);
  bindAfma6Robot(m);
  visp_active_py::finishModule(m);
}
