/*!
  \file Sequence.h
  \brief A recorded sequence in memory: what a loop saw (frames) and did (executed twists), with
  the camera, the target and the desired features; the form of a recording folder.
*/
#pragma once

#include <optional>
#include <functional>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/core/MotionLimits.h>
#include <visp_active/core/ServoSettings.h>

namespace visp_active
{
/*!
  \struct Sequence
  \brief A recording (docs/recordings.md) in memory, in SI units (m, rad, s) and pixels: the
  header of sequence.toml, then one row per frame (frames.csv), per control period (twists.csv)
  and per ground-truth pose (poses.csv), held as columns.

  Sequence::load() reads a recording folder into one, save() writes one out; SequenceRecorder
  writes one while a loop runs (and keeps it: SequenceRecorder::sequence()); SequenceReplay runs it
  through ActiveServo. The same reader, validator and writer serve Python (visp_active.Sequence).
  \code
  visp_active::Sequence seq = visp_active::Sequence::load("examples/replay-log");
  std::cout << seq.frameCount() << " frames, " << seq.periodCount() << " periods\n";
  \endcode The comment after each member names its file and key or column.

  A frame is exposed at its stamp and reaches the controller at its arrival; it is either an
  image file (frameImage, for the tag detector) or the 2N pixel coordinates of the points
  (frameCorners), one kind for the whole sequence. twist row k is the twist given to
  ActiveServo::update() at period k: the one the robot executed (see ActiveServo).
*/
struct Sequence {
  double px = 800;            //!< sequence.toml camera.px: focal length in pixels, x
  double py = 800;            //!< camera.py
  double u0 = 320;            //!< camera.u0: principal point (pixels)
  double v0 = 240;            //!< camera.v0
  unsigned int width = 640;   //!< camera.width (pixels)
  unsigned int height = 480;  //!< camera.height
  double rate = 0;            //!< camera.rate: frames per second, 0 for one at every control period
  double latency = 0;         //!< camera.latency (s): a frame's arrival when frames.csv gives none is stamp + this
  double dt = 1e-3;           //!< control.dt: the nominal control period (s), ServoSettings::dt
  /*! [servo]: the settings the servo ran with (data/paper.toml's keys and units, ServoSettings::keyValues()),
      which a replay runs unless given others; its dt and camera are the header's. Empty for a
      recording that does not carry them (the replay then takes the defaults or what it is given). */
  std::optional<ServoSettings> servo;
  vpMatrix points;            //!< target.points: N x 3, the target's points in its frame (m)
  vpColVector desiredFeatures; //!< desired.features: s* (2N, normalized: x, y per point)
  vpColVector desiredDepths;  //!< desired.depths: chi* (N, 1/m; inverse depths), empty when not known
  std::string folder;         //!< the folder the image names are relative to
  vpColVector frameStamp;     //!< frames.csv stamp: exposure times (s), one per frame
  vpColVector frameArrival;   //!< frames.csv arrival: when each frame reached the controller (s)
  std::vector<std::string> frameImage; //!< frames.csv image: file names relative to folder; empty for corner frames
  vpMatrix frameCorners;      //!< frames.csv u_i, v_i: pixels, one frame a row (F x 2N); 0 rows for image frames
  vpColVector periodStamp;    //!< twists.csv stamp: the time of each control period (s)
  vpColVector period;         //!< twists.csv period: the time since the previous period (s; the first is not used)
  vpMatrix twist;             //!< twists.csv vx ... wz: the executed twist (m/s, rad/s), one period a row (K x 6)
  vpColVector poseStamp;      //!< poses.csv stamp (s)
  vpMatrix pose;              //!< poses.csv tx ... rz: the true cMo as (t, theta-u) in m and rad, one a row (P x 6)
  /*! limits.csv: the robot's limits the servo was given at each period (ActiveServo::setMotionLimits),
      one per twists.csv row, in the units MotionLimits holds them; empty when the recording has
      none (a free camera, or a loop that did not record them). */
  std::vector<MotionLimits> limits;

  /*! N, the number of points. */
  unsigned int pointCount() const { return points.getRows(); }
  /*! F, the number of frames. */
  unsigned int frameCount() const { return frameStamp.size(); }
  /*! K, the number of control periods. */
  unsigned int periodCount() const { return periodStamp.size(); }
  /*! P, the number of ground-truth poses. */
  unsigned int poseCount() const { return poseStamp.size(); }
  /*! True when the frames are image files (for the detector), false when they are corners. */
  bool imageFrames() const { return !frameImage.empty(); }
  /*! The normalized features of corner frame \p k, x = (u - u0) / px, y = (v - v0) / py, into \p s (2N). */
  void frameFeatures(unsigned int k, vpColVector &s) const;
  /*! The pose of row \p k of poses.csv as a matrix. */
  vpHomogeneousMatrix poseAt(unsigned int k) const;

  /*!
    Throws std::invalid_argument naming the file, the row (1 for the first row under the header)
    or the key, and what is wrong: a camera, target or period out of range; columns of different
    lengths; a stamp not finite, or not after the previous row's (a duplicate said so); an arrival
    before its exposure; a frame exposed before the first control period; a period not positive
    or not the difference of its stamps (to 1e-9 of the time: ActiveServo's tolerance of stamps);
    a value not finite; an image name that is absolute, leaves the folder or names no PNG or
    binary PGM of maxval 255 of the camera's size (its header is read, not its pixels).
  */
  void validate() const;

  /*! \p settings with the recording's period (dt) and camera (the image the features must stay
      in): the servo a replay runs, and what validate() checks servo against. */
  ServoSettings ofRecording(ServoSettings settings) const;

  /*!
    Reads the recording folder \p folder (docs/recordings.md): sequence.toml (its keys, their types
    and [units], converted to SI units), frames.csv, twists.csv and, when it is there, poses.csv
    (each with its header row; columns in any order, each known), then validate(). The optional
    keys and columns default as the format says (arrival = stamp + camera.latency, period = the
    stamps' difference, camera.rate from the median interval of the exposures). Throws
    std::invalid_argument whose message starts with the file's path, then the row (1 for the first
    under the header) or the key, and says what is wrong: one line, nothing read in part.
  */
  static Sequence load(const std::string &folder);

  /*!
    Writes this sequence as the recording folder \p folder (created; its parent must exist), in SI
    units, every number the shortest text that reads back as the same double: load() of it gives
    this sequence again, but for the desired features, which go through pixels (they round once),
    and camera.rate, which is written. Image frames are copied from folder() under the recorder's
    names (images/000000.png, ...; PNG or PGM as they are, one format for all). Throws
    std::invalid_argument for what validate() refuses (before anything is written) or images of
    two formats, std::system_error (errno, the file's path) when a file cannot be written.
  */
  void save(const std::string &folder) const;

  /*!
    Reads frame \p k's image (image frames): the file opened as every file of a recording is (no
    symbolic link from the folder down, a regular file, never a pipe waited on, bounded in size)
    and its header checked (a PNG or a PGM of the camera's size) before \p decode gets the opened
    file as a path (/proc/self/fd/N: what was checked is what is read) and whether it is a PNG
    (else a PGM). Throws std::invalid_argument "image 'NAME': what is wrong" (no such file, a
    symbolic link, not a PNG or PGM file, another size, ...), as validate() names it.
  */
  void readFrameImage(unsigned int k, const std::function<void(const std::string &openedPath, bool png)> &decode) const;

private:
  friend class SequenceRecorder; // refuses at the call the row validate() would refuse in the file
  // one row of twists.csv (r: its index; previousStamp: the row before's, unused at r = 0)
  static void checkPeriodRow(unsigned int r, double stamp, double previousStamp, double period, const double *twist);
  // one row of frames.csv; start: the first control period's stamp; corners (count) or nullptr for an image
  static void checkFrameRow(unsigned int r, double stamp, double previousStamp, double arrival, double start,
                            const double *corners, unsigned int count);
  // one row of limits.csv; first: row 1's (the same numbers of rates and margins)
  static void checkLimitsRow(unsigned int r, const MotionLimits &limits, const MotionLimits &first);
  void validateHeader() const;
  void validateFrames() const;
  void validatePeriods() const;
  void validatePoses() const;
  void validateLimits() const;
};
} // namespace visp_active
