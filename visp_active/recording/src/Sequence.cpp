#include "ImageHeader.h"
#include "RecordingFile.h"

#include <visp_active/internal/Checks.h>
#include <visp_active/recording/Sequence.h>
#include <visp_active/core/SfmModel.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

namespace visp_active
{
namespace
{
// A stamp within this of another, relative to max(1 s, |t|), is the same time: ActiveServo's and
// CaseSimulation's tolerance of stamps, the rounding of the sums of the periods.
constexpr double kStampTolerance = 1e-9;

[[noreturn]] void refuse(const char *file, unsigned int row, const std::string &what)
{
  throw std::invalid_argument(std::string(file) + " row " + std::to_string(row + 1) + ": " + what);
}

void requireFiniteRow(const double *row, unsigned int n, unsigned int r, const char *file, const char *const *columns)
{
  for (unsigned int c = 0; c < n; ++c)
    if (!std::isfinite(row[c]))
      refuse(file, r, std::string(columns ? columns[c] : "a coordinate") + " = " + formatNumber(row[c]) +
                          " is not finite");
}

void requireFiniteRow(const vpMatrix &M, unsigned int r, const char *file, const char *const *columns)
{
  requireFiniteRow(M[r], M.getCols(), r, file, columns);
}

// A stamp finite and after the previous row's (row r > 0); a duplicate is said so, with the row it repeats.
void requireAfter(double stamp, double previous, unsigned int r, const char *file, const char *column)
{
  if (!std::isfinite(stamp))
    refuse(file, r, std::string(column) + " = " + formatNumber(stamp) + " is not finite");
  if (r == 0 || stamp > previous)
    return;
  const std::string at = std::string(column) + " " + exactNumber(stamp) + " s";
  if (stamp == previous)
    refuse(file, r, at + " is the same as row " + std::to_string(r) + "'s: a duplicated row");
  refuse(file, r, at + " is before row " + std::to_string(r) + "'s " + exactNumber(previous) +
                      " s: the rows must be in time order");
}

void requireIncreasing(const vpColVector &stamps, const char *file, const char *column)
{
  for (unsigned int r = 0; r < stamps.size(); ++r)
    requireAfter(stamps[r], r ? stamps[r - 1] : 0.0, r, file, column);
}

// What leaves a relative name inside its folder: not absolute, no ".." component, not empty.
bool insideFolder(const std::string &name)
{
  if (name.empty() || name[0] == '/')
    return false;
  std::istringstream parts(name);
  for (std::string part; std::getline(parts, part, '/');)
    if (part == "..")
      return false;
  return true;
}

} // namespace

void Sequence::frameFeatures(unsigned int k, vpColVector &s) const
{
  if (k >= frameCorners.getRows())
    throw std::invalid_argument("Sequence::frameFeatures: frame " + std::to_string(k) + " of " +
                                std::to_string(frameCorners.getRows()) + " corner frames");
  s.resize(frameCorners.getCols(), false);
  for (unsigned int i = 0; i + 1 < s.size(); i += 2) {
    s[i] = (frameCorners[k][i] - u0) / px;
    s[i + 1] = (frameCorners[k][i + 1] - v0) / py;
  }
}

vpHomogeneousMatrix Sequence::poseAt(unsigned int k) const
{
  if (k >= pose.getRows())
    throw std::invalid_argument("Sequence::poseAt: pose " + std::to_string(k) + " of " +
                                std::to_string(pose.getRows()));
  return vpHomogeneousMatrix(vpTranslationVector(pose[k][0], pose[k][1], pose[k][2]),
                             vpThetaUVector(pose[k][3], pose[k][4], pose[k][5]));
}

void Sequence::validate() const
{
  validateHeader();
  if (servo) {
    try {
      ofRecording(*servo).validate();
    } catch (const std::invalid_argument &err) {
      throw std::invalid_argument(std::string("sequence.toml [servo]: ") + err.what());
    }
  }
  validatePeriods();
  validateFrames();
  validatePoses();
  validateLimits();
}

ServoSettings Sequence::ofRecording(ServoSettings settings) const
{
  settings.dt = dt;
  settings.camera.width = width;
  settings.camera.height = height;
  settings.camera.px = px;
  settings.camera.py = py;
  settings.camera.u0 = u0;
  settings.camera.v0 = v0;
  return settings;
}

void Sequence::validateLimits() const
{
  if (limits.empty())
    return;
  if (limits.size() != periodCount())
    throw std::invalid_argument("limits.csv: " + std::to_string(limits.size()) + " rows for the " +
                                std::to_string(periodCount()) + " of twists.csv: one per control period");
  for (unsigned int r = 0; r < limits.size(); ++r)
    checkLimitsRow(r, limits[r], limits[0]);
}

void Sequence::checkLimitsRow(unsigned int r, const MotionLimits &limits, const MotionLimits &first)
{
  if (limits.rates.getRows() != first.rates.getRows() || limits.marginRates.getRows() != first.marginRates.getRows())
    refuse("limits.csv", r, "another number of rates or margins than row 1's: one robot for the recording");
  try {
    limits.validate();
  } catch (const std::invalid_argument &err) {
    refuse("limits.csv", r, err.what());
  }
}

void Sequence::validateHeader() const
{
  requirePositive(px, "sequence.toml camera.px");
  requirePositive(py, "sequence.toml camera.py");
  if (!std::isfinite(u0) || !std::isfinite(v0))
    throw std::invalid_argument("sequence.toml camera.u0 and camera.v0 must be finite");
  if (width == 0 || height == 0)
    throw std::invalid_argument("sequence.toml camera.width and camera.height must be at least 1 pixel");
  if (!(rate >= 0) || !std::isfinite(rate))
    throw std::invalid_argument("sequence.toml camera.rate must be >= 0 frames per second (0: one at every "
                                "control period), got " + formatNumber(rate));
  if (!(latency >= 0) || !std::isfinite(latency))
    throw std::invalid_argument("sequence.toml camera.latency must be >= 0 s, got " + formatNumber(latency));
  requirePositive(dt, "sequence.toml control.dt");
  if (rate * dt > 1 + 1e-9)
    throw std::invalid_argument("sequence.toml camera.rate = " + formatNumber(rate) + " frames/s is faster than "
                                "the control loop (1 / control.dt = " + formatNumber(1 / dt) + "/s)");
  const unsigned int n = pointCount();
  if (n > SfmModel::kMaxPoints) // the live path's bound: a period, and this validation, are linear in it
    throw std::invalid_argument("sequence.toml target.points: at most " + std::to_string(SfmModel::kMaxPoints) +
                                " points (SfmModel::kMaxPoints), got " + std::to_string(n));
  if (n < 3 || points.getCols() != 3)
    throw std::invalid_argument("sequence.toml target.points: at least 3 points of 3 coordinates, got " +
                                std::to_string(n) + " x " + std::to_string(points.getCols()));
  for (unsigned int i = 0; i < points.size(); ++i)
    if (!std::isfinite(points.data[i]))
      throw std::invalid_argument("sequence.toml target.points: point " + std::to_string(i / 3) + " is not finite");
  if (desiredFeatures.size() != 2 * n)
    throw std::invalid_argument("sequence.toml desired.features: " + std::to_string(n) + " points need " +
                                std::to_string(2 * n) + " coordinates, got " + std::to_string(desiredFeatures.size()));
  for (unsigned int i = 0; i < desiredFeatures.size(); ++i)
    if (!std::isfinite(desiredFeatures[i]))
      throw std::invalid_argument("sequence.toml desired.features: point " + std::to_string(i / 2) + " is not finite");
  if (desiredDepths.size() != 0 && desiredDepths.size() != n)
    throw std::invalid_argument("sequence.toml desired.depths: one per point (" + std::to_string(n) + "), got " +
                                std::to_string(desiredDepths.size()));
  for (unsigned int i = 0; i < desiredDepths.size(); ++i)
    if (!(desiredDepths[i] > 0) || !std::isfinite(desiredDepths[i]))
      throw std::invalid_argument("sequence.toml desired.depths: point " + std::to_string(i) +
                                  " is not in front of the camera");
}

void Sequence::validatePeriods() const
{
  const unsigned int K = periodCount();
  if (K == 0)
    throw std::invalid_argument("twists.csv: no rows: a sequence has at least one control period");
  if (period.size() != K || twist.getRows() != K || twist.getCols() != 6)
    throw std::invalid_argument("twists.csv: " + std::to_string(K) + " stamps, " + std::to_string(period.size()) +
                                " periods and " + std::to_string(twist.getRows()) + " x " +
                                std::to_string(twist.getCols()) + " twists: one of each per row, 6 twist columns");
  for (unsigned int r = 0; r < K; ++r)
    checkPeriodRow(r, periodStamp[r], r ? periodStamp[r - 1] : 0.0, period[r], twist[r]);
}

void Sequence::checkPeriodRow(unsigned int r, double stamp, double previousStamp, double period, const double *twist)
{
  static const char *const columns[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  requireAfter(stamp, previousStamp, r, "twists.csv", "stamp");
  if (!(period > 0) || !std::isfinite(period))
    refuse("twists.csv", r, "period = " + formatNumber(period) + " s is not a positive time");
  const double elapsed = r ? stamp - previousStamp : period;
  if (std::abs(elapsed - period) > kStampTolerance * std::max(1.0, std::abs(stamp)))
    refuse("twists.csv", r, "period = " + exactNumber(period) + " s, but the stamps are " + exactNumber(elapsed) +
                                " s apart: the servo's clock is the sum of the periods");
  requireFiniteRow(twist, 6, r, "twists.csv", columns);
}

void Sequence::checkFrameRow(unsigned int r, double stamp, double previousStamp, double arrival, double start,
                             const double *corners, unsigned int count)
{
  requireAfter(stamp, previousStamp, r, "frames.csv", "stamp");
  if (stamp < start - kStampTolerance * std::max(1.0, std::abs(start)))
    refuse("frames.csv", r, "stamp " + exactNumber(stamp) + " s is before the first control period "
                            "(twists.csv row 1, " + exactNumber(start) + " s): no controller was there to take it");
  if (!std::isfinite(arrival) || arrival < stamp)
    refuse("frames.csv", r, "arrival " + exactNumber(arrival) + " s is before its exposure (stamp " +
                                exactNumber(stamp) + " s)");
  if (corners)
    requireFiniteRow(corners, count, r, "frames.csv", nullptr);
}

void Sequence::validateFrames() const
{
  const unsigned int F = frameCount(), n = pointCount();
  if (F == 0)
    throw std::invalid_argument("frames.csv: no rows: a sequence has at least one frame");
  if (frameArrival.size() != F)
    throw std::invalid_argument("frames.csv: " + std::to_string(F) + " stamps and " +
                                std::to_string(frameArrival.size()) + " arrivals: one of each per row");
  const bool images = imageFrames();
  if (images && (frameImage.size() != F || frameCorners.getRows() != 0))
    throw std::invalid_argument("frames.csv: " + std::to_string(F) + " frames, " + std::to_string(frameImage.size()) +
                                " images and " + std::to_string(frameCorners.getRows()) +
                                " rows of corners: every frame is an image or every frame is corners");
  if (!images && (frameCorners.getRows() != F || frameCorners.getCols() != 2 * n))
    throw std::invalid_argument("frames.csv: " + std::to_string(F) + " frames of " + std::to_string(n) +
                                " points need " + std::to_string(F) + " x " + std::to_string(2 * n) + " corners, got " +
                                std::to_string(frameCorners.getRows()) + " x " +
                                std::to_string(frameCorners.getCols()));
  for (unsigned int r = 0; r < F; ++r) {
    checkFrameRow(r, frameStamp[r], r ? frameStamp[r - 1] : 0.0, frameArrival[r], periodStamp[0],
                  images ? nullptr : frameCorners[r], 2 * n);
    if (!images)
      continue;
    const std::string &name = frameImage[r];
    if (!insideFolder(name))
      refuse("frames.csv", r,
             "image '" + name + "': not a name inside the recording's folder (absolute, or with '..')");
    try {
      openFrameImage(*this, r);
    } catch (const std::invalid_argument &e) {
      refuse("frames.csv", r, imageProblem(*this, r, e));
    }
  }
}

std::string imageProblem(const Sequence &seq, unsigned int k, const std::invalid_argument &e)
{
  const std::string &name = seq.frameImage[k], path = seq.folder.empty() ? name : seq.folder + "/" + name;
  const std::string what = e.what();
  // the file's own path is the row's image: said once; a folder above it (a link) stays named
  return "image '" + name + "'" + (what.rfind(path, 0) == 0 ? what.substr(path.size()) : ": " + what);
}

RecordingFileHandle openFrameImage(const Sequence &seq, unsigned int k, ImageFormat *format)
{
  const unsigned int width = seq.width, height = seq.height;
  RecordingFileHandle file(seq.folder, seq.frameImage[k], kMaxImageBytes, "image");
  const std::string headText = file.head(kImageHeaderBytes);
  std::istringstream head(headText);
  unsigned int w = 0, h = 0;
  unsigned long maxValue = 0;
  const ImageFormat f = readImageHeader(head, w, h, maxValue);
  if (f == ImageFormat::None)
    throw std::invalid_argument(file.path() + ": not a PNG or PGM file");
  // ViSP's reader (vpImageIo::readPGM) takes binary PGM only, its grey levels as they are,
  // unscaled: another maxval is another image
  if (f == ImageFormat::Pgm && headText[1] == '2')
    throw std::invalid_argument(file.path() + ": a plain (P2) PGM; a frame is a binary (P5) PGM or a PNG");
  if (f == ImageFormat::Pgm && maxValue != 255)
    throw std::invalid_argument(file.path() + ": a PGM of maxval " + std::to_string(maxValue) +
                                "; a frame is an 8-bit grey image (maxval 255)");
  if (w != width || h != height)
    throw std::invalid_argument(file.path() + " is " + std::to_string(w) + "x" + std::to_string(h) +
                                " pixels, the camera's are " + std::to_string(width) + "x" + std::to_string(height) +
                                " (sequence.toml camera.width, camera.height)");
  if (format)
    *format = f;
  return file;
}

void Sequence::readFrameImage(unsigned int k, const std::function<void(const std::string &, bool)> &decode) const
{
  if (k >= frameImage.size())
    throw std::invalid_argument("Sequence::readFrameImage: frame " + std::to_string(k) + " of " +
                                std::to_string(frameImage.size()) + " image frames");
  ImageFormat format = ImageFormat::None;
  try {
    const RecordingFileHandle file = openFrameImage(*this, k, &format);
    decode(file.openedPath(), format == ImageFormat::Png);
  } catch (const std::invalid_argument &e) {
    throw std::invalid_argument(imageProblem(*this, k, e));
  }
}

void Sequence::validatePoses() const
{
  static const char *const columns[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  const unsigned int P = poseCount();
  if (pose.getRows() != P || (P > 0 && pose.getCols() != 6))
    throw std::invalid_argument("poses.csv: " + std::to_string(P) + " stamps and " + std::to_string(pose.getRows()) +
                                " x " + std::to_string(pose.getCols()) + " poses: one per row, 6 columns");
  requireIncreasing(poseStamp, "poses.csv", "stamp");
  for (unsigned int r = 0; r < P; ++r)
    requireFiniteRow(pose, r, "poses.csv", columns);
}
} // namespace visp_active
