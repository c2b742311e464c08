#include "casters.h"

#include <string>
#include <vector>

#include <visp_active/recording/Sequence.h>

namespace py = pybind11;
using visp_active::Sequence;

namespace
{
// A vector member of Sequence as Python sees it: a list of copies, set from a list of its items.
template <class T> py::list toList(const std::vector<T> &items)
{
  py::list out;
  for (const T &item : items)
    out.append(py::cast(item));
  return out;
}

template <class T> std::vector<T> fromList(const py::list &items)
{
  std::vector<T> out;
  out.reserve(items.size());
  for (py::handle item : items)
    out.push_back(item.cast<T>());
  return out;
}
} // namespace

void bindSequence(py::module_ &m)
{
  py::class_<Sequence>(m, "Sequence",
                       "A recording in memory, in SI units and pixels (docs/recordings.md): load() reads a "
                       "folder into one, save() writes one")
      .def(py::init<>())
      .def(py::init<const Sequence &>(), py::arg("other"), "a copy of another sequence")
      .def_static("load", &Sequence::load, py::arg("folder"), py::call_guard<py::gil_scoped_release>(),
                  "reads a recording folder; ValueError naming the file, the row or key and what is wrong")
      .def("save", &Sequence::save, py::arg("folder"), py::call_guard<py::gil_scoped_release>(),
           "writes the recording folder (created); ValueError for what validate() refuses, OSError when a file "
           "cannot be written")
      .def_readwrite("px", &Sequence::px)
      .def_readwrite("py", &Sequence::py)
      .def_readwrite("u0", &Sequence::u0)
      .def_readwrite("v0", &Sequence::v0)
      .def_readwrite("width", &Sequence::width)
      .def_readwrite("height", &Sequence::height)
      .def_readwrite("rate", &Sequence::rate, "camera.rate: frames per second, 0 for one at every control period")
      .def_readwrite("latency", &Sequence::latency, "camera.latency (s): the arrival when frames.csv gives none")
      .def_readwrite("dt", &Sequence::dt, "control.dt: the nominal control period (s)")
      .def_property(
          "servo",
          [](const Sequence &q) -> py::object { return q.servo ? py::cast(*q.servo) : py::none(); },
          [](Sequence &q, const py::object &settings) {
            if (settings.is_none())
              q.servo.reset();
            else
              q.servo = settings.cast<visp_active::ServoSettings>(); // a Scenario gives its servo's part
          },
          "[servo]: the ServoSettings the servo ran with (a replay runs them), None when not recorded")
      .def("of_recording", &Sequence::ofRecording, py::arg("settings"),
           "settings with the recording's dt and camera: the servo a replay runs")
      .def_readwrite("points", &Sequence::points, "target.points (N x 3, m)")
      .def_readwrite("desired_features", &Sequence::desiredFeatures, "s* (2N, normalized)")
      .def_readwrite("desired_depths", &Sequence::desiredDepths, "chi* (N, 1/m), empty when not known")
      .def_readwrite("folder", &Sequence::folder, "where the image names are relative to")
      .def_readwrite("frame_stamp", &Sequence::frameStamp, "frames.csv stamp: exposure times (s)")
      .def_readwrite("frame_arrival", &Sequence::frameArrival, "frames.csv arrival (s)")
      .def_property(
          "frame_image", [](const Sequence &q) { return toList(q.frameImage); },
          [](Sequence &q, const py::list &names) { q.frameImage = fromList<std::string>(names); },
          "frames.csv image: names relative to folder (a list of str); empty for corner frames")
      .def_property(
          "limits", [](const Sequence &q) { return toList(q.limits); },
          [](Sequence &q, const py::list &limits) { q.limits = fromList<visp_active::MotionLimits>(limits); },
          "limits.csv: the robot's MotionLimits the servo was given at each period (a list); empty without")
      .def_readwrite("frame_corners", &Sequence::frameCorners, "frames.csv u_i, v_i (F x 2N pixels)")
      .def_readwrite("period_stamp", &Sequence::periodStamp, "twists.csv stamp (s)")
      .def_readwrite("period", &Sequence::period, "twists.csv period (s)")
      .def_readwrite("twist", &Sequence::twist, "twists.csv vx ... wz (K x 6, m/s and rad/s)")
      .def_readwrite("pose_stamp", &Sequence::poseStamp, "poses.csv stamp (s)")
      .def_readwrite("pose", &Sequence::pose, "poses.csv tx ... rz (P x 6, m and theta-u rad)")
      .def_property_readonly("point_count", &Sequence::pointCount)
      .def_property_readonly("frame_count", &Sequence::frameCount)
      .def_property_readonly("period_count", &Sequence::periodCount)
      .def_property_readonly("pose_count", &Sequence::poseCount)
      .def_property_readonly("image_frames", &Sequence::imageFrames)
      .def(
          "frame_features",
          [](const Sequence &q, unsigned int k) {
            vpColVector s;
            q.frameFeatures(k, s);
            return s;
          },
          py::arg("k"), "the normalized features of corner frame k (2N)")
      .def("pose_at", &Sequence::poseAt, py::arg("k"), "row k of poses.csv as a 4x4 cMo")
      .def("validate", &Sequence::validate, "ValueError naming the file and row of what is wrong");
}
