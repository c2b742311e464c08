// visp_active._recording (visp_active::recording): the recording format, in memory and written.
#include "module.h"

namespace py = pybind11;

void bindSequence(py::module_ &m);
void bindSequenceRecorder(py::module_ &m);

PYBIND11_MODULE(_recording, m)
{
  m.doc() = "visp_active::recording: a recording in memory (Sequence) and a loop writing one (SequenceRecorder)";
  visp_active_py::importModules({"visp_active._core"});
  bindSequence(m);
  bindSequenceRecorder(m);
  visp_active_py::finishModule(m);
}
