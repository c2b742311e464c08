/*!
  \file SequenceRecorder.h
  \brief Writes a recording folder (docs/recordings.md) from any loop, row by row.
*/
#pragma once

#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include <visp_active/recording/Sequence.h>

namespace visp_active
{
/*!
  \class SequenceRecorder
  \brief Records what a loop saw and did in the format of docs/recordings.md: sequence.toml at
  construction, then a row of frames.csv per frame, of twists.csv per control period and of
  poses.csv per ground-truth pose, as they come. CaseSimulation records with one; so can any loop:
  \code
  visp_active::Sequence header;                // camera, target.points, desired features, dt, rate, latency
  visp_active::SequenceRecorder recorder("run1", header);
  // each control period, with the twist passed to servo.update() (the one the robot executed):
  recorder.period(t, elapsed, u);
  if (newFrame) recorder.frame(exposure, features);   // normalized features, written in pixels
  recorder.close();
  \endcode

  Numbers are written as the shortest text that reads back as the same double (as Python's repr),
  in m, rad, s and pixels ([units]); so a recording read back holds the values written, but for
  the corners and desired features, which go through pixels (x = (u - u0) / px rounds once).
  The files are written in a folder of its own beside \p folder (".NAME.rec-XXXXXX") and published
  at \p folder by close() in one rename, with complete.toml written last: a loop killed or a
  recorder destroyed unclosed leaves that folder, a partial recording that replay refuses, and
  never a recording that reads as complete. An existing \p folder is replaced only when it holds a
  complete recording and nothing else; anything else there is refused at construction.
*/
class SequenceRecorder
{
public:
  /*! What the frames are: corners (pixels, written in frames.csv) or image files. */
  enum class Frames {
    Corners, //!< the 2N pixel coordinates of the points in each row of frames.csv
    Images   //!< an image file per frame (images/NNNNNN.EXT), its name in frames.csv
  };

  /*!
    Starts the recording of \p folder (its parent must exist; \p folder absent, empty or a complete
    recording, which close() replaces: else std::invalid_argument naming what is there) and writes
    sequence.toml from the header members of \p header (camera, rate, latency, dt, target,
    desired features and depths; its rows are not written), then the headers of frames.csv,
    twists.csv and, when \p poses, poses.csv. \p imageFormat: "png" or "pgm", the images'.
    Throws std::invalid_argument for a header Sequence::validate() refuses or another format,
    std::system_error (its errno, the file's path as what_arg) when one cannot be written, as every
    row does.
  */
  SequenceRecorder(const std::string &folder, const Sequence &header, Frames frames = Frames::Corners,
                   bool poses = true, const std::string &imageFormat = "png");
  /*! Closes the files; unless close() was called, the recording stays partial (unpublished). */
  ~SequenceRecorder();
  SequenceRecorder(const SequenceRecorder &) = delete;
  SequenceRecorder &operator=(const SequenceRecorder &) = delete;

  /*! A control period at time \p stamp, \p elapsed since the previous one (0: the header's dt, as
      ActiveServo::update() reads it), with the twist \p u (6) given to the servo there.
      Throws std::invalid_argument, writing nothing, for a row Sequence::validate() would refuse
      (a stamp not after the previous, a period not positive or not the stamps' difference, a
      value not finite). */
  void period(double stamp, double elapsed, const vpColVector &u);
  /*! A frame of normalized features \p s (2N), exposed at \p stamp, written in pixels; it reached
      the controller at \p arrival (NaN: stamp + the header's latency). Frames::Corners only.
      Refused as period() is (a frame before the first period, out of order, arriving before its
      exposure). */
  void frame(double stamp, const vpColVector &s, double arrival = std::numeric_limits<double>::quiet_NaN());
  /*! The name (relative to folder()) under which the next image frame is to be written, by the
      caller: images/000000.png, images/000001.png, ... */
  std::string nextImageName() const;
  /*! Where the next image frame is to be written now, by the caller: nextImageName() inside the
      folder being written (published at folder() by close()). */
  std::string nextImagePath() const;
  /*! An image frame written at nextImagePath(), exposed at \p stamp, arrived at
      \p arrival (NaN: stamp + latency). Frames::Images only. */
  void imageFrame(double stamp, double arrival = std::numeric_limits<double>::quiet_NaN());
  /*! The robot's limits \p limits given to the servo at the period of \p stamp (one call per
      period, in order, after that period's period(); an arm's, ActiveServo::setMotionLimits()):
      limits.csv, which a replay gives the servo again. The first call fixes the number of rates
      and margins. Refused as period() is (a stamp that is not the next period's, limits that
      MotionLimits::validate() refuses). */
  void limits(double stamp, const MotionLimits &limits);
  /*! The true pose cMo at \p stamp (when constructed with poses). */
  void pose(double stamp, const vpHomogeneousMatrix &cMo);
  /*! Flushes and closes the files; throws std::system_error naming the file when one failed, then
      validates the recording as a replay reads it (Sequence::validate(): std::invalid_argument
      naming the folder, the file and the row), writes complete.toml and publishes the folder at
      folder() (std::invalid_argument if something else has come there meanwhile: the recording is
      kept, its folder named). Later rows are refused (std::logic_error). */
  void close();
  /*! Closes the files and removes what was written: nothing is published (a run that ran no
      control period, an unreachable pose's, has nothing a replay could take). Later rows are
      refused (std::logic_error). */
  void discard();

  /*! What was recorded so far, in memory: the header and every row (as read back, to the rounding
      of the pixels). */
  Sequence sequence() const;
  /*! The folder it publishes at close(). */
  const std::string &folder() const { return m_folder; }
  /*! What its frames are. */
  Frames frames() const { return m_frames; }
  /*! True when it writes poses.csv. */
  bool poses() const { return m_poses; }
  /*! The control periods recorded so far. */
  unsigned int periodCount() const { return static_cast<unsigned int>(m_periodStamp.size()); }
  /*! True while rows may be added (until close() or discard()). */
  bool isOpen() const { return m_open; }

private:
  friend struct Sequence; // Sequence::save() writes its rows as they are (pixels, poses as (t, theta-u))
  void require(Frames frames, const char *what) const;
  void writeRow(std::ofstream &out, const char *file, const double *values, unsigned int count,
                const std::string &last = std::string());
  void frameRow(double stamp, double arrival, const double *pixels, const std::string &image);
  void poseRow(double stamp, const double *pose);

  std::string m_folder, m_staging, m_imageFormat; // m_staging: where the files are until close()
  Frames m_frames;
  Sequence m_header;
  std::ofstream m_framesFile, m_twistsFile, m_posesFile, m_limitsFile;
  bool m_poses, m_open = true;
  // the rows kept for sequence(): columns growing by push_back (a vpMatrix would copy at each row)
  std::vector<double> m_frameStamp, m_frameArrival, m_corners, m_periodStamp, m_period, m_twist, m_poseStamp, m_pose;
  std::vector<std::string> m_images;
  std::vector<MotionLimits> m_limits;
};
} // namespace visp_active
