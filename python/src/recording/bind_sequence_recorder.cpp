#include "casters.h"

#include <cerrno>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>

#include <visp_active/recording/SequenceRecorder.h>

namespace py = pybind11;
using visp_active::SequenceRecorder;

void bindSequenceRecorder(py::module_ &m)
{
  // A write that failed (SequenceRecorder, ImageSensor::writeFrame: the path as what_arg) is an
  // OSError with its errno and file name, as a failed write of Python's own: the command line's
  // status 3 for a full or read-only disk, named by the user's path.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const std::system_error &err) {
      const int code = err.code().category() == std::generic_category() ? err.code().value() : EIO;
      std::string path = err.what();
      const std::string suffix = ": " + err.code().message();
      if (path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
        path.resize(path.size() - suffix.size());
      const py::object error = py::module_::import("builtins").attr("OSError")(code, std::strerror(code), path);
      PyErr_SetObject(reinterpret_cast<PyObject *>(Py_TYPE(error.ptr())), error.ptr());
    }
  });
  py::class_<SequenceRecorder, std::shared_ptr<SequenceRecorder>> recorder(
      m, "SequenceRecorder", "Writes a recording folder row by row (docs/recordings.md)");
  py::enum_<SequenceRecorder::Frames>(recorder, "Frames", "What a recording's frames are")
      .value("CORNERS", SequenceRecorder::Frames::Corners, "the pixel coordinates of the points")
      .value("IMAGES", SequenceRecorder::Frames::Images, "an image file per frame");
  recorder
      .def(py::init<const std::string &, const visp_active::Sequence &, SequenceRecorder::Frames, bool,
                    const std::string &>(),
           py::arg("folder"), py::arg("header"), py::arg("frames") = SequenceRecorder::Frames::Corners,
           py::arg("poses") = true, py::arg("image_format") = "png",
           "creates folder and writes sequence.toml from the header's camera, target, desired features and dt")
      .def_property_readonly("_address", visp_active_py::address<SequenceRecorder>())
      .def("period", &SequenceRecorder::period, py::arg("stamp"), py::arg("elapsed"), py::arg("u"),
           "a control period and the twist given to the servo there")
      .def("frame", &SequenceRecorder::frame, py::arg("stamp"), py::arg("s"),
           py::arg("arrival") = std::numeric_limits<double>::quiet_NaN(),
           "a frame of normalized features (written in pixels); arrival NaN: stamp + latency")
      .def_property_readonly("next_image_name", &SequenceRecorder::nextImageName,
                             "the next image frame's name in the recording (images/NNNNNN.png)")
      .def_property_readonly("next_image_path", &SequenceRecorder::nextImagePath,
                             "where the caller writes the next image frame now (published at folder by close())")
      .def("image_frame", &SequenceRecorder::imageFrame, py::arg("stamp"),
           py::arg("arrival") = std::numeric_limits<double>::quiet_NaN(), "an image frame written at next_image_path")
      .def("pose", &SequenceRecorder::pose, py::arg("stamp"), py::arg("cMo"), "the true pose at stamp")
      .def("limits", &SequenceRecorder::limits, py::arg("stamp"), py::arg("limits"),
           "the robot's MotionLimits given to the servo at the period of stamp (limits.csv), after its period()")
      .def("close", &SequenceRecorder::close, "flushes and closes the files; OSError when one failed")
      .def("discard", &SequenceRecorder::discard, "closes the files and removes what was written: nothing published")
      .def_property_readonly("period_count", &SequenceRecorder::periodCount, "the control periods recorded so far")
      .def_property_readonly("sequence", &SequenceRecorder::sequence, "what was recorded so far, in memory (a copy)")
      .def_property_readonly("folder", &SequenceRecorder::folder)
      .def_property_readonly("frames", &SequenceRecorder::frames)
      .def_property_readonly("poses", &SequenceRecorder::poses, "whether it writes poses.csv")
      .def_property_readonly("is_open", &SequenceRecorder::isOpen, "rows may be added (until close())");
}
