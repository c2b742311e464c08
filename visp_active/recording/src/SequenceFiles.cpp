// Sequence::load() and Sequence::save(): the one reader and writer of a recording folder.
#include "CsvReader.h"
#include "ImageHeader.h"
#include "LimitsColumns.h"
#include "RecordingFile.h"
#include "TomlReader.h"

#include <visp_active/internal/Checks.h>
#include <visp_active/internal/TargetPoints.h>
#include <visp_active/core/CameraSettings.h>
#include <visp_active/core/SfmModel.h>
#include <visp_active/recording/Sequence.h>
#include <visp_active/recording/SequenceRecorder.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <system_error>

#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

namespace visp_active
{
namespace
{
namespace fs = std::filesystem;
using toml::Value;

constexpr std::size_t kMaxHeaderBytes = std::size_t(16) << 20; // as data/paper.toml's reader: no header is larger
constexpr std::size_t kMaxTableBytes = std::size_t(1) << 30;   // 1 GB: hours of control periods at 1 kHz
// No setting is physical beyond this (m, s, pixels): larger is a typo (visp_active.config's MAX_MAGNITUDE).
constexpr double kMaxSettingMagnitude = 1e15;
constexpr long long kMaxImageSide = CameraSettings::kMaxSide; // TagDetector's largest side

constexpr int kVersion = 1;
const char *const kTwistColumns[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
const char *const kPoseColumns[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};

// [units]: each key, its names and their factor to SI (m, rad, s); pixels are the image unit.
struct Unit {
  const char *name;
  double factor;
};
struct UnitKey {
  const char *key;
  std::vector<Unit> names;
};
const UnitKey kUnits[4] = {{"length", {{"m", 1.0}, {"mm", 1e-3}}},
                           {"angle", {{"rad", 1.0}, {"deg", M_PI / 180}}},
                           {"time", {{"s", 1.0}, {"ms", 1e-3}}},
                           {"image", {{"px", 1.0}}}};

struct HeaderKey {
  const char *key;
  bool required;
};
const HeaderKey kHeaderKeys[] = {
    {"version", true},         {"units.length", true},    {"units.angle", true},      {"units.time", true},
    {"units.image", true},     {"camera.px", true},       {"camera.py", true},        {"camera.u0", true},
    {"camera.v0", true},       {"camera.width", true},    {"camera.height", true},    {"camera.rate", false},
    {"camera.latency", false}, {"target.points", true},   {"desired.features", false}, {"desired.pose", false},
    {"desired.depths", false}, {"control.dt", true}};

// [servo.SECTION] key = value: the settings the servo ran with (ServoSettings::keyValues())
const char *const kServo = "servo.";
const std::vector<std::pair<std::string, SettingValue>> &servoKeyList()
{
  static const std::vector<std::pair<std::string, SettingValue>> keys = ServoSettings().keyValues();
  return keys;
}

// The folder's path as the messages name it: no trailing '/'. A NUL byte would cut the path the
// system sees short of the one named: refused.
std::string folderName(const std::string &folder)
{
  if (folder.find('\0') != std::string::npos)
    throw std::invalid_argument("a recording's folder name holds a NUL byte: " +
                                singleQuoted(folder.substr(0, folder.find('\0'))) + "...");
  std::string name = folder;
  while (name.size() > 1 && name.back() == '/')
    name.pop_back();
  return name;
}

/*! sequence.toml, read: every key known, every required one there; its values read on demand,
    each of its type, converted by [units]. The errors name the file and the key. */
class Header
{
public:
  explicit Header(const std::string &folder) : m_path(folder + "/sequence.toml")
  {
    const std::string text = readRecordingFile(folder, "sequence.toml", kMaxHeaderBytes, "TOML");
    std::vector<toml::Entry> entries;
    try {
      entries = toml::parse(text);
    } catch (const std::invalid_argument &err) {
      refuse(std::string("not valid TOML: ") + err.what());
    }
    for (toml::Entry &entry : entries) {
      if (entry.value.kind == Value::Kind::Table)
        continue; // an inline table: its keys are entries of their own
      if (entry.key.rfind(kServo, 0) == 0) { // [servo.*]: ServoSettings::keyValues()'s keys
        const std::string setting = entry.key.substr(std::strlen(kServo));
        if (std::none_of(servoKeyList().begin(), servoKeyList().end(), [&](const auto &k) { return k.first == setting; }))
          refuse("unknown key '" + shortened(entry.key) + "' ([servo] holds data/paper.toml's keys of the servo: " +
                 servoKeys() + ")");
        m_servo.emplace_back(setting, std::move(entry.value));
        continue;
      }
      if (std::none_of(std::begin(kHeaderKeys), std::end(kHeaderKeys),
                       [&](const HeaderKey &k) { return entry.key == k.key; }))
        refuse("unknown key '" + shortened(entry.key) + "' (known: " + knownKeys() + ", servo.*)");
      m_values.emplace(entry.key, std::move(entry.value));
    }
    for (const HeaderKey &k : kHeaderKeys)
      if (k.required && !has(k.key))
        refuse(std::string("key '") + k.key + "' is missing" +
               (std::string(k.key).rfind("units.", 0) == 0 ? " (each unit is stated: a missing one is not assumed)" : ""));
    const Value &version = at("version");
    if (version.kind != Value::Kind::Integer || version.integer != kVersion)
      refuse("key 'version': this is visp-active's recording format " + std::to_string(kVersion) + ", got " +
             version.show());
    for (const UnitKey &unit : kUnits) {
      const std::string key = std::string("units.") + unit.key;
      const Value &v = at(key);
      const auto name = std::find_if(unit.names.begin(), unit.names.end(), [&](const Unit &u) {
        return v.kind == Value::Kind::String && v.text == u.name;
      });
      if (name == unit.names.end()) {
        std::string names;
        for (const Unit &u : unit.names)
          names += (names.empty() ? "" : ", ") + std::string("\"") + u.name + "\"";
        refuse("key '" + key + "': one of " + names + ", got " + v.show());
      }
      m_scale[unit.key] = name->factor;
    }
  }

  [[noreturn]] void refuse(const std::string &what) const { throw std::invalid_argument(m_path + ": " + what); }
  [[noreturn]] void refuse(const std::string &key, const std::string &what) const
  {
    refuse("key '" + key + "': " + what);
  }
  bool has(const std::string &key) const { return m_values.count(key) != 0; }

  /*! The [servo] tables as ServoSettings (from the defaults: a key not there keeps its default), or
      none when the header has no [servo] table. */
  std::optional<ServoSettings> servo() const
  {
    if (m_servo.empty())
      return std::nullopt;
    ServoSettings settings;
    for (const auto &[setting, v] : m_servo) {
      const std::string key = kServo + setting;
      SettingValue value;
      if (v.kind == Value::Kind::Boolean) {
        value.kind = SettingValue::Kind::Flag;
        value.flag = v.boolean;
      } else if (v.kind == Value::Kind::String) {
        value.kind = SettingValue::Kind::Name;
        value.name = v.text;
      } else {
        value.number = number(key, v);
      }
      try {
        settings.setKey(setting, value);
      } catch (const std::invalid_argument &err) {
        refuse(key, std::string(err.what()).substr(setting.size() + 2) + ", got " + v.show());
      }
    }
    return settings;
  }
  const Value &at(const std::string &key) const { return m_values.at(key); }
  /*! The factor of [units] \p name ("length", "angle", "time") to SI. */
  double scale(const char *name) const { return m_scale.at(name); }

  /*! A finite number of a sane size at \p key (the rules of visp_active.config.parse_number). */
  double number(const std::string &key) const { return number(key, at(key)); }
  double number(const std::string &key, const Value &v) const
  {
    if (v.kind == Value::Kind::Integer)
      return checkedNumber(key, static_cast<double>(v.integer), v);
    if (v.kind != Value::Kind::Float)
      refuse(key, "expected a number, got " + v.show());
    if (v.outOfRange)
      refuse(key, "expected a number within the range of a double (about 1.8e308, at least 2.2e-308), got a float "
                  "beyond it");
    return checkedNumber(key, v.number, v);
  }

  /*! An integer from \p low to \p high at \p key. */
  long long integer(const std::string &key, long long low, long long high) const
  {
    const Value &v = at(key);
    if (v.kind != Value::Kind::Integer || v.integer < low || v.integer > high)
      refuse(key, "expected an integer from " + std::to_string(low) + " to " + std::to_string(high) + ", got " +
                      v.show());
    return v.integer;
  }

  /*! The array at \p key; \p count values unless count is 0. */
  const std::vector<Value> &list(const std::string &key, std::size_t count, const char *what) const
  {
    const Value &v = at(key);
    if (v.kind != Value::Kind::Array || (count && v.items.size() != count))
      refuse(key, std::string("expected ") + (count ? std::to_string(count) + " values" : "a list") + " (" + what +
                      "), got " + v.show());
    return v.items;
  }

  /*! The array of arrays at \p key as a matrix of \p width columns, each value times \p factor;
      \p count rows unless count is 0. */
  vpMatrix rows(const std::string &key, unsigned int width, const char *what, std::size_t count, double factor) const
  {
    const std::vector<Value> &items = list(key, count, what);
    const bool shaped = !items.empty() && std::all_of(items.begin(), items.end(), [&](const Value &r) {
      return r.kind == Value::Kind::Array && r.items.size() == width;
    });
    if (!shaped)
      refuse(key, std::string("expected a list of ") + what + ", got " + at(key).show());
    vpMatrix M(static_cast<unsigned int>(items.size()), width);
    for (unsigned int r = 0; r < M.getRows(); ++r)
      for (unsigned int c = 0; c < width; ++c)
        M[r][c] = number(key, items[r].items[c]) * factor;
    return M;
  }

private:
  double checkedNumber(const std::string &key, double x, const Value &v) const
  {
    if (!std::isfinite(x))
      refuse(key, "expected a finite number, got " + v.show());
    if (std::abs(x) > kMaxSettingMagnitude)
      refuse(key, "expected a number of magnitude at most 1e+15, got " + v.show());
    if (x != 0 && std::abs(x) < DBL_MIN)
      refuse(key, v.show() + " is a subnormal number (below 2.2e-308): no setting takes such a value");
    return x + 0.0; // -0.0 -> 0.0
  }
  static std::string knownKeys()
  {
    std::string keys;
    for (const HeaderKey &k : kHeaderKeys)
      keys += (keys.empty() ? "" : ", ") + std::string(k.key);
    return keys;
  }

  static std::string servoKeys()
  {
    std::string keys;
    for (const auto &k : servoKeyList())
      keys += (keys.empty() ? "" : ", ") + k.first;
    return shortened(keys);
  }

  std::string m_path;
  std::map<std::string, Value> m_values;
  std::vector<std::pair<std::string, Value>> m_servo; // [servo.*] without "servo."
  std::map<std::string, double> m_scale;
};

// A cell without the white space around it (a column's name, a text cell).
std::string trimmed(std::string_view s)
{
  const auto first = s.find_first_not_of(" \t\r\n\f\v"), last = s.find_last_not_of(" \t\r\n\f\v");
  return first == std::string_view::npos ? std::string() : std::string(s.substr(first, last - first + 1));
}

/*! A CSV file of the recording, read: its header names known columns, once each, the required
    ones all there; every row of the header's width; each cell a number but in the text columns.
    The errors name the file and the row (1 for the first under the header). */
class Table
{
public:
  /*! The required columns of a file whose columns its header says (limits.csv: how many rates and
      margins), from the header's names (none for an empty file). */
  using RequiredOf = std::function<std::vector<std::string>(const std::vector<std::string> &header)>;

  Table(const std::string &folder, const std::string &name, const std::vector<std::string> &required,
        const std::vector<std::string> &optional, const std::vector<std::string> &text = {})
    : Table(folder, name, [&required](const std::vector<std::string> &) { return required; }, optional, text)
  {
  }

  Table(const std::string &folder, const std::string &name, const RequiredOf &requiredOf,
        const std::vector<std::string> &optional = {}, const std::vector<std::string> &text = {})
    : m_path(folder + "/" + name)
  {
    const std::string content = readRecordingFile(folder, name, kMaxTableBytes, "CSV");
    std::unique_ptr<CsvRows> parsed;
    try {
      parsed = std::make_unique<CsvRows>(content);
    } catch (const std::invalid_argument &err) {
      refuse(err.what());
    }
    const CsvRows &rows = *parsed;
    if (rows.size() == 0)
      refuse("empty: expected the header row " + joined(requiredOf({})));
    std::vector<std::string> names;
    for (std::size_t c = 0; c < rows.width(0); ++c)
      names.push_back(trimmed(rows.cell(0, c)));
    const std::vector<std::string> required = requiredOf(names);
    std::map<std::string, bool> known; // name -> a text column
    for (const std::string &name : required)
      known[name] = false;
    for (const std::string &name : optional)
      known[name] = false;
    for (const std::string &name : text)
      known[name] = true;
    std::vector<bool> isText;
    for (const std::string &name : names) {
      const auto k = known.find(name);
      if (k == known.end())
        refuse("header: unknown column " + singleQuoted(name) + " (columns: " + shortened(joined(required) + "," +
                                                                                    joined(optional)) + ")");
      if (m_index.count(name))
        refuse("header: column '" + name + "' twice");
      m_index[name] = m_header.size();
      m_header.push_back(name);
      isText.push_back(k->second);
    }
    for (const std::string &name : required)
      if (!m_index.count(name))
        refuse("header: column '" + name + "' is missing (columns: " + joined(required) + ", then optionally " +
               (optional.empty() ? "none" : shortened(joined(optional))) + ")");
    m_rows = rows.size() - 1;
    m_numbers.assign(m_header.size(), std::vector<double>());
    m_text.assign(m_header.size(), std::vector<std::string>());
    for (std::vector<double> &column : m_numbers)
      column.reserve(m_rows);
    for (std::size_t r = 1; r < rows.size(); ++r) {
      if (rows.width(r) != m_header.size())
        refuse(r, std::to_string(rows.width(r)) + " cells, the header has " + std::to_string(m_header.size()) + " (" +
                      shortened(joined(m_header)) + ")");
      for (std::size_t c = 0; c < m_header.size(); ++c) {
        const std::string_view cell = rows.cell(r, c);
        if (isText[c]) {
          m_text[c].push_back(trimmed(cell));
          continue;
        }
        double x;
        if (!parseNumber(cell, x))
          refuse(r, m_header[c] + " = " + singleQuoted(std::string(cell)) + " is not a number");
        m_numbers[c].push_back(x);
      }
    }
  }

  [[noreturn]] void refuse(const std::string &what) const { throw std::invalid_argument(m_path + ": " + what); }
  [[noreturn]] void refuse(std::size_t row, const std::string &what) const
  {
    throw std::invalid_argument(m_path + " row " + std::to_string(row) + ": " + what);
  }
  bool has(const std::string &name) const { return m_index.count(name) != 0; }
  unsigned int rows() const { return static_cast<unsigned int>(m_rows); }
  /*! The column \p name times \p factor. */
  vpColVector column(const std::string &name, double factor = 1) const
  {
    const std::vector<double> &v = m_numbers[m_index.at(name)];
    vpColVector c(static_cast<unsigned int>(v.size()));
    for (unsigned int k = 0; k < c.size(); ++k)
      c[k] = v[k] * factor;
    return c;
  }
  /*! The columns \p names as a matrix, column j times factors[j]. */
  vpMatrix columns(const std::vector<std::string> &names, const std::vector<double> &factors) const
  {
    vpMatrix M(rows(), static_cast<unsigned int>(names.size()));
    for (unsigned int j = 0; j < M.getCols(); ++j) {
      const std::vector<double> &v = m_numbers[m_index.at(names[j])];
      for (unsigned int k = 0; k < M.getRows(); ++k)
        M[k][j] = v[k] * factors[j];
    }
    return M;
  }
  const std::vector<std::string> &text(const std::string &name) const { return m_text[m_index.at(name)]; }

private:
  static std::string joined(const std::vector<std::string> &names)
  {
    std::string out;
    for (const std::string &n : names)
      out += (out.empty() ? "" : ",") + n;
    return out;
  }

  std::string m_path;
  std::vector<std::string> m_header;
  std::map<std::string, std::size_t> m_index;
  std::size_t m_rows = 0;
  std::vector<std::vector<double>> m_numbers;
  std::vector<std::vector<std::string>> m_text;
};

// The header's camera, control period, target and desired features into seq.
void readHeader(const Header &h, Sequence &seq)
{
  const double length = h.scale("length"), time = h.scale("time"), angle = h.scale("angle");
  seq.px = h.number("camera.px");
  seq.py = h.number("camera.py");
  seq.u0 = h.number("camera.u0");
  seq.v0 = h.number("camera.v0");
  seq.width = static_cast<unsigned int>(h.integer("camera.width", 1, kMaxImageSide));
  seq.height = static_cast<unsigned int>(h.integer("camera.height", 1, kMaxImageSide));
  if (static_cast<double>(seq.width) * seq.height > CameraSettings::kMaxPixels) // before any frame is allocated
    h.refuse("camera.width", std::to_string(seq.width) + " x " + std::to_string(seq.height) + " pixels: at most " +
                                 std::to_string(static_cast<long long>(CameraSettings::kMaxPixels)) +
                                 " (64 Mpx), the frames a live camera may have (CameraSettings::kMaxPixels)");
  seq.rate = h.has("camera.rate") ? h.number("camera.rate") / time : -1; // -1: from the frames, below
  seq.latency = h.has("camera.latency") ? h.number("camera.latency") * time : 0;
  seq.dt = h.number("control.dt") * time;
  seq.servo = h.servo();
  seq.points = h.rows("target.points", 3, "[X, Y, Z] points", 0, length);
  const unsigned int n = seq.pointCount();
  if (n > SfmModel::kMaxPoints) // before frames.csv's 2N columns are read
    h.refuse("target.points", "at most " + std::to_string(SfmModel::kMaxPoints) + " points (SfmModel::kMaxPoints), got " +
                                  std::to_string(n));

  const bool features = h.has("desired.features"), pose = h.has("desired.pose");
  if (features == pose)
    h.refuse(std::string("give the desired features or the desired pose: one of the keys 'desired.features' and "
                         "'desired.pose', ") + (features ? "not both" : "none is there"));
  if (pose && h.has("desired.depths"))
    h.refuse("desired.depths", "the desired pose gives them; leave it out");
  if (features) {
    const vpMatrix pixels = h.rows("desired.features", 2, "[u, v] pixel coordinates", n, 1.0);
    seq.desiredFeatures.resize(2 * n);
    for (unsigned int i = 0; i < n; ++i) {
      seq.desiredFeatures[2 * i] = (pixels[i][0] - seq.u0) / seq.px;
      seq.desiredFeatures[2 * i + 1] = (pixels[i][1] - seq.v0) / seq.py;
    }
    if (h.has("desired.depths")) {
      const std::vector<Value> &depths = h.list("desired.depths", n, "a depth per point");
      seq.desiredDepths.resize(n);
      for (unsigned int i = 0; i < n; ++i)
        seq.desiredDepths[i] = 1 / (h.number("desired.depths", depths[i]) * length);
    }
    return;
  }
  const std::vector<Value> &values = h.list("desired.pose", 6, "tx, ty, tz, rx, ry, rz");
  double p[6];
  for (unsigned int k = 0; k < 6; ++k)
    p[k] = h.number("desired.pose", values[k]) * (k < 3 ? length : angle);
  const vpHomogeneousMatrix cdMo(vpTranslationVector(p[0], p[1], p[2]), vpThetaUVector(p[3], p[4], p[5]));
  const int behind = projectPoints(seq.points, cdMo, seq.desiredFeatures, seq.desiredDepths);
  if (behind >= 0)
    h.refuse("desired.pose", "point " + std::to_string(behind) + " is behind the camera (Z <= 0)");
}

void readTwists(const fs::path &folder, const Header &h, Sequence &seq)
{
  const std::vector<std::string> twist(std::begin(kTwistColumns), std::end(kTwistColumns));
  std::vector<std::string> required = {"stamp"};
  required.insert(required.end(), twist.begin(), twist.end());
  const Table table(folder.string(), "twists.csv", required, {"period"});
  const double time = h.scale("time"), linear = h.scale("length") / time, angular = h.scale("angle") / time;
  seq.periodStamp = table.column("stamp", time);
  if (table.has("period")) {
    seq.period = table.column("period", time);
  } else { // the differences of the stamps; the first period is not used
    seq.period.resize(table.rows());
    for (unsigned int k = 0; k < table.rows(); ++k)
      seq.period[k] = k ? seq.periodStamp[k] - seq.periodStamp[k - 1] : seq.dt;
  }
  seq.twist = table.columns(twist, {linear, linear, linear, angular, angular, angular});
}

void readFrames(const fs::path &folder, const Header &h, Sequence &seq)
{
  const unsigned int n = seq.pointCount();
  std::vector<std::string> corners;
  for (unsigned int i = 0; i < n; ++i) {
    corners.push_back("u_" + std::to_string(i));
    corners.push_back("v_" + std::to_string(i));
  }
  std::vector<std::string> optional = {"arrival"};
  optional.insert(optional.end(), corners.begin(), corners.end());
  const Table table(folder.string(), "frames.csv", {"stamp"}, optional, {"image"});
  const bool images = table.has("image");
  const auto given = std::find_if(corners.begin(), corners.end(), [&](const std::string &c) { return table.has(c); });
  if (images && given != corners.end())
    table.refuse("header: an image column and corner columns (" + *given + "): a frame is one or the other");
  const auto missing = std::find_if(corners.begin(), corners.end(), [&](const std::string &c) { return !table.has(c); });
  if (!images && missing != corners.end())
    table.refuse("header: column '" + *missing + "' is missing: each frame is an image (an image column) or the "
                 "pixels u_i, v_i of each of the " + std::to_string(n) + " points");
  const double time = h.scale("time");
  seq.frameStamp = table.column("stamp", time);
  if (table.has("arrival")) {
    seq.frameArrival = table.column("arrival", time);
  } else {
    seq.frameArrival = seq.frameStamp;
    for (unsigned int k = 0; k < seq.frameArrival.size(); ++k)
      seq.frameArrival[k] += seq.latency;
  }
  if (images)
    seq.frameImage = table.text("image");
  else
    seq.frameCorners = table.columns(corners, std::vector<double>(corners.size(), 1.0));
  if (seq.rate >= 0)
    return;
  // camera.rate not given: 1 / the median interval between the exposures; under 1.5 dt, a frame at
  // every period (0): a jittering loop's median falls either side of dt
  std::vector<double> gaps;
  for (unsigned int k = 1; k < seq.frameCount(); ++k)
    gaps.push_back(seq.frameStamp[k] - seq.frameStamp[k - 1]);
  double gap = 0;
  if (!gaps.empty()) {
    const std::size_t mid = gaps.size() / 2;
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(mid), gaps.end());
    gap = gaps[mid];
    if (gaps.size() % 2 == 0)
      gap = (*std::max_element(gaps.begin(), gaps.begin() + static_cast<long>(mid)) + gap) / 2;
  }
  seq.rate = gap >= 1.5 * seq.dt ? 1 / gap : 0.0;
}

void readPoses(const fs::path &folder, const Header &h, Sequence &seq)
{
  if (!existsInRecording(folder.string(), "poses.csv"))
    return; // optional: no truth recorded
  const std::vector<std::string> pose(std::begin(kPoseColumns), std::end(kPoseColumns));
  std::vector<std::string> required = {"stamp"};
  required.insert(required.end(), pose.begin(), pose.end());
  const Table table(folder.string(), "poses.csv", required, {});
  const double length = h.scale("length"), angle = h.scale("angle");
  seq.poseStamp = table.column("stamp", h.scale("time"));
  seq.pose = table.columns(pose, {length, length, length, angle, angle, angle});
}

// limits.csv (optional): its header says how many rates (bound0, bound1, ...) and margins (band0,
// ...) the robot has, and then which columns each row must hold; values as MotionLimits holds them.
void readLimits(const fs::path &folder, const Header &h, Sequence &seq)
{
  if (!existsInRecording(folder.string(), "limits.csv"))
    return; // optional: a free camera, or a loop that did not record its robot's limits
  LimitsColumns columns(0, 0); // from the header: how many rates and margins
  const Table table(folder.string(), "limits.csv", [&columns](const std::vector<std::string> &header) {
    columns = LimitsColumns::of(header);
    return columns.all();
  });
  const unsigned int m = static_cast<unsigned int>(columns.bounds.size()),
                     p = static_cast<unsigned int>(columns.bands.size());
  const vpColVector stamp = table.column("stamp", h.scale("time"));
  const vpMatrix A = table.columns(columns.rates, std::vector<double>(6 * m, 1.0)),
                 b = table.columns(columns.bounds, std::vector<double>(m, 1.0)),
                 G = table.columns(columns.marginRates, std::vector<double>(6 * p, 1.0)),
                 margin = table.columns(columns.margins, std::vector<double>(p, 1.0)),
                 band = table.columns(columns.bands, std::vector<double>(p, 1.0));
  seq.limits.resize(table.rows());
  for (unsigned int r = 0; r < table.rows(); ++r) {
    if (r >= seq.periodCount() || stamp[r] != seq.periodStamp[r])
      table.refuse(r + 1, "stamp " + exactNumber(stamp[r]) + " s is not the period's of twists.csv row " +
                              std::to_string(r + 1) + ": one row of limits per control period, in order");
    MotionLimits &l = seq.limits[r];
    l.rates.resize(m, 6);
    l.rateBound.resize(m);
    l.marginRates.resize(p, 6);
    l.margins.resize(p);
    l.bands.resize(p);
    std::copy(A[r], A[r] + 6 * m, l.rates.data);
    std::copy(b[r], b[r] + m, l.rateBound.data);
    std::copy(G[r], G[r] + 6 * p, l.marginRates.data);
    std::copy(margin[r], margin[r] + p, l.margins.data);
    std::copy(band[r], band[r] + p, l.bands.data);
  }
}

// complete.toml, written last by the recorder: without it the recording is partial (refused before
// anything else is read, so that what is missing is what is named).
void requireCompleteMarker(const std::string &folder)
{
  if (!existsInRecording(folder, kCompleteFile))
    throw std::invalid_argument(folder + "/" + kCompleteFile + ": missing: a partial recording (its recorder was "
                                "killed or never closed; one written by hand ends with this file, docs/recordings.md)");
}

// complete.toml's counts: the rows each table must have (a table cut short or edited is named).
void readCompleteMarker(const fs::path &folder, const Sequence &seq)
{
  const std::string path = (folder / kCompleteFile).string();
  std::vector<toml::Entry> entries;
  try {
    entries = toml::parse(readRecordingFile(folder.string(), kCompleteFile, kMaxHeaderBytes, "TOML"));
  } catch (const std::invalid_argument &err) {
    const std::string what = err.what();
    throw std::invalid_argument(what.rfind(path, 0) == 0 ? what : path + ": not valid TOML: " + what);
  }
  const std::pair<const char *, std::size_t> counts[4] = {{"frames", seq.frameCount()},
                                                          {"periods", seq.periodCount()},
                                                          {"poses", seq.poseCount()},
                                                          {"limits", seq.limits.size()}};
  for (const auto &[key, rows] : counts) {
    const auto e = std::find_if(entries.begin(), entries.end(), [&](const toml::Entry &x) { return x.key == key; });
    if (e == entries.end() || e->value.kind != Value::Kind::Integer)
      throw std::invalid_argument(path + ": key '" + key + "' " + (e == entries.end() ? "is missing" : "is not an integer") +
                                  " (frames, periods, poses, limits: the rows of each table)");
    if (static_cast<unsigned long long>(e->value.integer) != rows || e->value.integer < 0)
      throw std::invalid_argument(path + ": " + key + " = " + std::to_string(e->value.integer) + ", the tables hold " +
                                  std::to_string(rows) + ": a partial or edited recording");
  }
  for (const toml::Entry &e : entries)
    if (std::none_of(std::begin(counts), std::end(counts), [&](const auto &c) { return e.key == c.first; }))
      throw std::invalid_argument(path + ": unknown key '" + shortened(e.key) + "' (frames, periods, poses, limits)");
}
} // namespace

Sequence Sequence::load(const std::string &where)
{
  const std::string name = folderName(where);
  std::error_code err;
  const fs::file_status status = fs::status(name, err);
  if (!fs::is_directory(status))
    throw std::invalid_argument(name + ": " + (fs::exists(status) ? "not a folder" : "no such folder") +
                                ": a recording is a folder of sequence.toml, frames.csv, twists.csv (and optionally "
                                "poses.csv)");
  const fs::path folder(name);
  requireCompleteMarker(name);
  const Header header(folder.string());
  Sequence seq;
  seq.folder = name;
  readHeader(header, seq);
  readTwists(folder, header, seq);
  readFrames(folder, header, seq);
  readPoses(folder, header, seq);
  readLimits(folder, header, seq);
  try {
    seq.validate();
  } catch (const std::invalid_argument &e) { // "twists.csv row 7: ...": the file in the folder
    throw std::invalid_argument(name + "/" + e.what());
  }
  readCompleteMarker(folder, seq); // last: a table cut at a row's end is valid, and shorter than the marker says
  return seq;
}

void Sequence::save(const std::string &where) const
{
  validate();
  ImageFormat format = ImageFormat::None;
  for (unsigned int k = 0; k < frameImage.size(); ++k) { // validate() read each header: one format for all
    ImageFormat f = ImageFormat::None;
    openFrameImage(*this, k, &f);
    if (k > 0 && f != format)
      throw std::invalid_argument("Sequence::save: the images are PNG and PGM (frames.csv row " +
                                  std::to_string(k + 1) + "): the recorder writes one format");
    format = f;
  }
  const std::string name = folderName(where);
  SequenceRecorder out(name, *this, imageFrames() ? SequenceRecorder::Frames::Images : SequenceRecorder::Frames::Corners,
                       poseCount() > 0, format == ImageFormat::Pgm ? "pgm" : "png");
  for (unsigned int k = 0; k < periodCount(); ++k)
    out.period(periodStamp[k], period[k], vpColVector(twist.getRow(k).t()));
  for (unsigned int k = 0; k < frameCount(); ++k) {
    if (!imageFrames()) {
      out.frameRow(frameStamp[k], frameArrival[k], frameCorners[k], std::string());
      continue;
    }
    writeNewRecordingFile(out.nextImagePath(), openFrameImage(*this, k).read());
    out.frameRow(frameStamp[k], frameArrival[k], nullptr, out.nextImageName());
  }
  for (unsigned int k = 0; k < poseCount(); ++k)
    out.poseRow(poseStamp[k], pose[k]);
  for (unsigned int k = 0; k < limits.size(); ++k)
    out.limits(periodStamp[k], limits[k]);
  out.close();
}
} // namespace visp_active
