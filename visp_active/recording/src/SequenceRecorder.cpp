#include "LimitsColumns.h"
#include "RecordingFile.h"
#include "TomlReader.h"

#include <visp_active/internal/Checks.h>
#include <visp_active/recording/SequenceRecorder.h>

#include <cerrno>
#include <cmath>
#include <cstdio>

#include <sys/stat.h>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>

#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>

namespace visp_active
{
namespace
{
const char *const kFramesFile = "frames.csv", *const kTwistsFile = "twists.csv", *const kPosesFile = "poses.csv",
                 *const kLimitsFile = "limits.csv";

/*! The error of a write that failed: the errno the failing call left (EIO when none), and the
    file's path as its what_arg (the bindings make it the OSError's filename). */
[[noreturn]] void writeFailed(const std::string &path)
{
  throw std::system_error(errno ? errno : EIO, std::generic_category(), path);
}

/*! What Sequence::validate() would refuse in the file, refused at the call: nothing is written. */
template <typename Check> void refusedAtTheCall(const char *what, Check check)
{
  try {
    check();
  } catch (const std::invalid_argument &err) {
    throw std::invalid_argument(std::string("SequenceRecorder::") + what + ": " + err.what() + " (not recorded)");
  }
}

// Opens \p name in the staging folder; a failure names it as the recording's (\p folder), where
// the user looks for it, not the hidden folder it is written in.
void openFile(std::ofstream &out, const std::string &staging, const std::string &folder, const std::string &name)
{
  errno = 0;
  out.open(staging + "/" + name, std::ios::out | std::ios::trunc);
  if (!out)
    writeFailed(folder + "/" + name);
}

template <typename Row> std::string tomlRows(unsigned int rows, Row row)
{
  std::string text = "[";
  for (unsigned int r = 0; r < rows; ++r)
    text += (r ? ", " : "") + row(r);
  return text + "]";
}

void append(std::vector<double> &dst, const double *values, unsigned int count)
{
  dst.insert(dst.end(), values, values + count);
}

vpColVector column(const std::vector<double> &v)
{
  vpColVector c(static_cast<unsigned int>(v.size()));
  std::copy(v.begin(), v.end(), c.data);
  return c;
}

vpMatrix rows(const std::vector<double> &v, unsigned int cols)
{
  vpMatrix M(static_cast<unsigned int>(v.size() / cols), cols);
  std::copy(v.begin(), v.end(), M.data);
  return M;
}
} // namespace

SequenceRecorder::SequenceRecorder(const std::string &folder, const Sequence &header, Frames frames, bool poses,
                                   const std::string &imageFormat)
  : m_folder(folder), m_imageFormat(imageFormat), m_frames(frames), m_header(header), m_poses(poses)
{
  if (imageFormat != "png" && imageFormat != "pgm")
    throw std::invalid_argument("SequenceRecorder: the image format is \"png\" or \"pgm\", got \"" + imageFormat +
                                "\"");
  // the header as validate() sees it: one period and one frame of the right kind, stand-ins
  Sequence check = header;
  check.folder.clear();
  check.periodStamp = vpColVector(1, 0.0);
  check.period = vpColVector(1, header.dt);
  check.twist = vpMatrix(1, 6, 0.0);
  check.frameStamp = check.frameArrival = vpColVector(1, 0.0);
  check.frameImage.clear();
  check.frameCorners = vpMatrix(1, 2 * header.pointCount(), 0.0);
  check.poseStamp = vpColVector();
  check.pose = vpMatrix();
  check.validate();
  m_header.frameStamp = m_header.frameArrival = m_header.periodStamp = m_header.period = m_header.poseStamp =
      vpColVector();
  m_header.frameImage.clear();
  m_header.frameCorners = m_header.twist = m_header.pose = vpMatrix();
  m_header.folder = folder;

  // nothing is written where something else is (a link, another's files, a partial recording):
  // the rows go to a folder of our own beside it, published by close() once complete
  const std::string problem = recordingTargetProblem(folder);
  if (!problem.empty())
    throw std::invalid_argument("SequenceRecorder: " + folder + ": " + problem);
  m_staging = makeStagingFolder(folder);
  if (frames == Frames::Images && ::mkdir((m_staging + "/images").c_str(), 0777) != 0)
    writeFailed(m_folder + "/images");

  const Sequence &h = header;
  const unsigned int n = h.pointCount();
  std::ofstream toml;
  openFile(toml, m_staging, m_folder, "sequence.toml");
  toml << "# A visp-active recording (docs/recordings.md), written by visp_active::SequenceRecorder\n"
       << "version = 1\n\n[units]\nlength = \"m\"\nangle = \"rad\"\ntime = \"s\"\nimage = \"px\"\n\n"
       << "[camera]\npx = " << toml::floatText(h.px) << "\npy = " << toml::floatText(h.py) << "\nu0 = " << toml::floatText(h.u0)
       << "\nv0 = " << toml::floatText(h.v0) << "\nwidth = " << h.width << "\nheight = " << h.height
       << "\nrate = " << toml::floatText(h.rate) << "  # frames per second; 0: one at every control period"
       << "\nlatency = " << toml::floatText(h.latency) << "\n\n[target]\npoints = "
       << tomlRows(n, [&](unsigned int i) {
            return "[" + toml::floatText(h.points[i][0]) + ", " + toml::floatText(h.points[i][1]) + ", " +
                   toml::floatText(h.points[i][2]) + "]";
          })
       << "\n\n[desired]\nfeatures = "
       << tomlRows(n, [&](unsigned int i) {
            return "[" + toml::floatText(h.px * h.desiredFeatures[2 * i] + h.u0) + ", " +
                   toml::floatText(h.py * h.desiredFeatures[2 * i + 1] + h.v0) + "]";
          })
       << "  # pixels\n";
  if (h.desiredDepths.size())
    toml << "depths = " << tomlRows(n, [&](unsigned int i) { return toml::floatText(1 / h.desiredDepths[i]); }) << "\n";
  toml << "\n[control]\ndt = " << toml::floatText(h.dt) << "\n";
  if (h.servo) { // [servo.observer], [servo.control], ...: a table per section of data/paper.toml
    toml << "\n# the settings the servo ran with, in data/paper.toml's keys and units: a replay runs them\n";
    std::string section;
    for (const auto &[key, value] : h.servo->keyValues()) {
      const std::string table = key.substr(0, key.find('.')), name = key.substr(key.find('.') + 1);
      if (table != section)
        toml << (section.empty() ? "" : "\n") << "[servo." << table << "]\n";
      section = table;
      toml << name << " = "
           << (value.kind == SettingValue::Kind::Number ? toml::floatText(value.number)
               : value.kind == SettingValue::Kind::Flag ? std::string(value.flag ? "true" : "false")
                                                        : "\"" + value.name + "\"")
           << "\n";
    }
  }
  toml.close();
  if (!toml)
    writeFailed(m_folder + "/sequence.toml");

  openFile(m_framesFile, m_staging, m_folder, kFramesFile);
  m_framesFile << "stamp,arrival";
  if (frames == Frames::Images)
    m_framesFile << ",image";
  else
    for (unsigned int i = 0; i < n; ++i)
      m_framesFile << ",u_" << i << ",v_" << i;
  m_framesFile << "\n";
  openFile(m_twistsFile, m_staging, m_folder, kTwistsFile);
  m_twistsFile << "stamp,period,vx,vy,vz,wx,wy,wz\n";
  if (poses) {
    openFile(m_posesFile, m_staging, m_folder, kPosesFile);
    m_posesFile << "stamp,tx,ty,tz,rx,ry,rz\n";
  }
}

SequenceRecorder::~SequenceRecorder()
{
  // not closed: the rows so far stay where they were written, a partial recording (no marker),
  // never published as a complete one
  for (std::ofstream *file : {&m_framesFile, &m_twistsFile, &m_posesFile, &m_limitsFile})
    if (file->is_open())
      file->close();
}

void SequenceRecorder::require(Frames frames, const char *what) const
{
  if (!m_open)
    throw std::logic_error(std::string("SequenceRecorder::") + what + ": the recording of " + m_folder +
                           " is closed");
  if (frames != m_frames)
    throw std::invalid_argument(std::string("SequenceRecorder::") + what + ": this recording's frames are " +
                                (m_frames == Frames::Images ? "images" : "corners"));
}

void SequenceRecorder::writeRow(std::ofstream &out, const char *file, const double *values, unsigned int count,
                                const std::string &last)
{
  errno = 0;
  for (unsigned int i = 0; i < count; ++i)
    out << (i ? "," : "") << exactNumber(values[i]);
  if (!last.empty())
    out << ',' << last;
  out << '\n';
  if (!out)
    writeFailed(m_folder + "/" + file);
}

void SequenceRecorder::period(double stamp, double elapsed, const vpColVector &u)
{
  require(m_frames, "period");
  if (u.size() != 6)
    throw std::invalid_argument("SequenceRecorder::period: the twist has 6 entries, got " + std::to_string(u.size()));
  if (elapsed == 0) // as ActiveServo::update() reads it
    elapsed = m_header.dt;
  const unsigned int r = static_cast<unsigned int>(m_periodStamp.size());
  refusedAtTheCall("period", [&] { Sequence::checkPeriodRow(r, stamp, r ? m_periodStamp.back() : 0.0, elapsed, u.data); });
  const double row[8] = {stamp, elapsed, u[0], u[1], u[2], u[3], u[4], u[5]};
  writeRow(m_twistsFile, kTwistsFile, row, 8);
  m_periodStamp.push_back(stamp);
  m_period.push_back(elapsed);
  append(m_twist, u.data, 6);
}

void SequenceRecorder::frameRow(double stamp, double arrival, const double *pixels, const std::string &image)
{
  if (std::isnan(arrival))
    arrival = stamp + m_header.latency;
  const unsigned int count = pixels ? 2 * m_header.pointCount() : 0;
  const unsigned int r = static_cast<unsigned int>(m_frameStamp.size());
  // (a frame may come before its period's row; one before the first period is close()'s to refuse)
  const double start = m_periodStamp.empty() ? -std::numeric_limits<double>::infinity() : m_periodStamp.front();
  refusedAtTheCall(pixels ? "frame" : "imageFrame", [&] {
    Sequence::checkFrameRow(r, stamp, r ? m_frameStamp.back() : 0.0, arrival, start, pixels, count);
  });
  std::vector<double> row = {stamp, arrival};
  row.insert(row.end(), pixels, pixels + count);
  writeRow(m_framesFile, kFramesFile, row.data(), static_cast<unsigned int>(row.size()), image);
  m_frameStamp.push_back(stamp);
  m_frameArrival.push_back(arrival);
  append(m_corners, pixels, count);
  if (!image.empty())
    m_images.push_back(image);
}

void SequenceRecorder::frame(double stamp, const vpColVector &s, double arrival)
{
  require(Frames::Corners, "frame");
  const unsigned int n = m_header.pointCount();
  if (s.size() != 2 * n)
    throw std::invalid_argument("SequenceRecorder::frame: " + std::to_string(n) + " points need " +
                                std::to_string(2 * n) + " features, got " + std::to_string(s.size()));
  std::vector<double> pixels(2 * n);
  for (unsigned int i = 0; i < n; ++i) {
    pixels[2 * i] = m_header.px * s[2 * i] + m_header.u0;
    pixels[2 * i + 1] = m_header.py * s[2 * i + 1] + m_header.v0;
  }
  frameRow(stamp, arrival, pixels.data(), std::string());
}

std::string SequenceRecorder::nextImagePath() const { return m_staging + "/" + nextImageName(); }

std::string SequenceRecorder::nextImageName() const
{
  char name[40];
  std::snprintf(name, sizeof name, "images/%06zu.%s", m_frameStamp.size(), m_imageFormat.c_str());
  return name;
}

void SequenceRecorder::imageFrame(double stamp, double arrival)
{
  require(Frames::Images, "imageFrame");
  frameRow(stamp, arrival, nullptr, nextImageName());
}

void SequenceRecorder::pose(double stamp, const vpHomogeneousMatrix &cMo)
{
  require(m_frames, "pose");
  if (!m_poses)
    throw std::logic_error("SequenceRecorder::pose: this recording has no poses.csv (constructed without poses)");
  vpRotationMatrix R;
  cMo.extract(R);
  const vpThetaUVector tu(R);
  const double pose[6] = {cMo[0][3], cMo[1][3], cMo[2][3], tu[0], tu[1], tu[2]};
  poseRow(stamp, pose);
}

void SequenceRecorder::poseRow(double stamp, const double *pose)
{
  const double row[7] = {stamp, pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]};
  writeRow(m_posesFile, kPosesFile, row, 7);
  m_poseStamp.push_back(stamp);
  append(m_pose, pose, 6);
}

void SequenceRecorder::limits(double stamp, const MotionLimits &limits)
{
  require(m_frames, "limits");
  const unsigned int r = static_cast<unsigned int>(m_limits.size());
  refusedAtTheCall("limits", [&] {
    if (r >= m_periodStamp.size() || stamp != m_periodStamp[r])
      throw std::invalid_argument(std::string("limits.csv row ") + std::to_string(r + 1) + ": stamp " +
                                  exactNumber(stamp) + " s is not the next period's (twists.csv row " +
                                  std::to_string(r + 1) +
                                  (r < m_periodStamp.size() ? ", " + exactNumber(m_periodStamp[r]) + " s)" : ", not recorded yet)"));
    Sequence::checkLimitsRow(r, limits, r ? m_limits.front() : limits);
  });
  const unsigned int m = limits.rates.getRows(), p = limits.marginRates.getRows();
  if (r == 0) { // the header row, LimitsColumns' names
    openFile(m_limitsFile, m_staging, m_folder, kLimitsFile);
    const std::vector<std::string> names = LimitsColumns(m, p).all();
    for (size_t c = 0; c < names.size(); ++c)
      m_limitsFile << (c ? "," : "") << names[c];
    m_limitsFile << "\n";
  }
  std::vector<double> row = {stamp}; // in LimitsColumns' order: A, b, G, m, beta
  row.insert(row.end(), limits.rates.data, limits.rates.data + 6 * m);
  row.insert(row.end(), limits.rateBound.data, limits.rateBound.data + m);
  row.insert(row.end(), limits.marginRates.data, limits.marginRates.data + 6 * p);
  row.insert(row.end(), limits.margins.data, limits.margins.data + p);
  row.insert(row.end(), limits.bands.data, limits.bands.data + p);
  writeRow(m_limitsFile, kLimitsFile, row.data(), static_cast<unsigned int>(row.size()));
  m_limits.push_back(limits);
}

void SequenceRecorder::close()
{
  if (!m_open)
    return;
  m_open = false;
  const char *names[4] = {kFramesFile, kTwistsFile, kPosesFile, kLimitsFile};
  std::ofstream *files[4] = {&m_framesFile, &m_twistsFile, &m_posesFile, &m_limitsFile};
  for (unsigned int f = 0; f < 4; ++f) {
    if (!files[f]->is_open())
      continue;
    errno = 0;
    files[f]->close();
    if (!*files[f])
      writeFailed(m_folder + "/" + names[f]);
  }
  // the recording as replay will read it: what the rows' checks cannot see (no period, no frame,
  // poses out of order, an image the caller did not write) is refused now, not at the replay
  Sequence written = sequence();
  written.folder = m_staging;
  try {
    written.validate();
  } catch (const std::invalid_argument &err) {
    throw std::invalid_argument("SequenceRecorder::close: " + m_folder + ": " + err.what() +
                                " (not published: the rows are in " + m_staging + ")");
  }
  // the marker last, once every file is whole: its counts are the tables' rows
  const std::string marker = std::string("# written last by visp_active::SequenceRecorder::close(): the recording is "
                                         "complete (docs/recordings.md)\nframes = ") +
                             std::to_string(m_frameStamp.size()) + "\nperiods = " + std::to_string(m_periodStamp.size()) +
                             "\nposes = " + std::to_string(m_poseStamp.size()) + "\nlimits = " +
                             std::to_string(m_limits.size()) + "\n";
  writeNewRecordingFile(m_staging + "/" + kCompleteFile, marker);
  publishRecording(m_staging, m_folder);
}

void SequenceRecorder::discard()
{
  if (!m_open)
    return;
  m_open = false;
  for (std::ofstream *file : {&m_framesFile, &m_twistsFile, &m_posesFile, &m_limitsFile})
    if (file->is_open())
      file->close();
  removeRecording(m_staging);
}

Sequence SequenceRecorder::sequence() const
{
  Sequence s = m_header;
  s.frameStamp = column(m_frameStamp);
  s.frameArrival = column(m_frameArrival);
  s.frameImage = m_images;
  if (m_frames == Frames::Corners)
    s.frameCorners = rows(m_corners, 2 * m_header.pointCount());
  s.periodStamp = column(m_periodStamp);
  s.period = column(m_period);
  s.twist = rows(m_twist, 6);
  s.poseStamp = column(m_poseStamp);
  s.pose = rows(m_pose, 6);
  s.limits = m_limits;
  return s;
}
} // namespace visp_active
