// visp_active._vision (visp_active::vision): the rendered AprilTag, ViSP's detector, the image sensor,
// the replay of recorded sequences.
#include "module.h"

namespace py = pybind11;

void bindTagScene(py::module_ &m);
void bindTagDetector(py::module_ &m);
void bindTagTracker(py::module_ &m);
void bindImageSensor(py::module_ &m);
void bindSequenceReplay(py::module_ &m);

PYBIND11_MODULE(_vision, m)
{
  m.doc() = "visp_active::vision: image mode's camera (TagScene, TagDetector, TagTracker, ImageSensor) and the replay of recordings";
  visp_active_py::importModules({"visp_active._core", "visp_active._recording"});
  bindTagScene(m);
  bindTagDetector(m);
  bindTagTracker(m);
  bindImageSensor(m);
  bindSequenceReplay(m);
  visp_active_py::finishModule(m);
}
