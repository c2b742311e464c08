// Sequence::load and Sequence::save: the one reader and writer of a recording folder, read back
// and replayed as the command line replays it.
#include <gtest/gtest.h>

#include "CsvText.h"
#include "RecordingHeader.h"
#include "TempFolder.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <visp_active/recording/SequenceRecorder.h>
#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/vision/SequenceReplay.h>

using namespace visp_active;
using visp_active_test::freshFolder;
using visp_active_test::headerOf;
using visp_active_test::kExampleLog;
namespace fs = std::filesystem;

namespace
{

// A CSV file of numbers as {column: values}; "nan" reads as NaN.
std::map<std::string, std::vector<double>> readColumns(const fs::path &file)
{
  const std::vector<std::string> rows = visp_active_test::lines(file);
  const std::vector<std::string> names = visp_active_test::cells(rows.at(0));
  std::map<std::string, std::vector<double>> columns;
  for (size_t r = 1; r < rows.size(); ++r) {
    const std::vector<double> values = visp_active_test::numbers(rows[r]);
    for (size_t c = 0; c < names.size(); ++c)
      columns[names[c]].push_back(c < values.size() ? values[c] : std::nan(""));
  }
  return columns;
}

// Sample k, entry j of a row-major log series of \p width entries per sample.
double at(const std::vector<double> &series, size_t width, size_t k, size_t j) { return series[k * width + j]; }

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void expectSameMatrix(const vpMatrix &a, const vpMatrix &b, const char *what)
{
  ASSERT_EQ(a.getRows(), b.getRows()) << what;
  ASSERT_EQ(a.getCols(), b.getCols()) << what;
  for (unsigned int i = 0; i < a.size(); ++i)
    ASSERT_EQ(a.data[i], b.data[i]) << what << " entry " << i;
}

void expectSameRows(const Sequence &a, const Sequence &b)
{
  expectSameMatrix(a.periodStamp, b.periodStamp, "period stamps");
  expectSameMatrix(a.period, b.period, "periods");
  expectSameMatrix(a.twist, b.twist, "twists");
  expectSameMatrix(a.frameStamp, b.frameStamp, "frame stamps");
  expectSameMatrix(a.frameArrival, b.frameArrival, "arrivals");
  expectSameMatrix(a.frameCorners, b.frameCorners, "corners");
  expectSameMatrix(a.poseStamp, b.poseStamp, "pose stamps");
  expectSameMatrix(a.pose, b.pose, "poses");
  EXPECT_EQ(a.frameImage, b.frameImage);
  expectSameMatrix(a.points, b.points, "target points");
  EXPECT_EQ(a.px, b.px);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.latency, b.latency);
  EXPECT_EQ(a.dt, b.dt);
}

std::string readText(const fs::path &file)
{
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeText(const fs::path &file, const std::string &text) { std::ofstream(file, std::ios::binary) << text; }

// The message Sequence::load throws for \p folder, or "" when it reads.
std::string loadError(const fs::path &folder)
{
  try {
    Sequence::load(folder.string());
  } catch (const std::invalid_argument &err) {
    return err.what();
  }
  return std::string();
}
} // namespace

TEST(SequenceLoad, TheExampleLogReplaysToTheValuesOfTheCommandLine)
{
  const Sequence seq = Sequence::load(kExampleLog);
  EXPECT_TRUE(seq.imageFrames());
  EXPECT_EQ(seq.pointCount(), 4u);
  EXPECT_EQ(seq.rate, 30.0) << "camera.rate as written";
  SequenceReplay replay(seq, ServoSettings()); // `visp-active replay`'s defaults: data/paper.toml's are ServoSettings'
  const ReplayLog &log = replay.run();
  ASSERT_EQ(log.size(), seq.periodCount());
  EXPECT_EQ(log.status, "ok") << log.message;

  const char *csv = std::getenv("VISP_ACTIVE_REPLAY_CSV"); // ctest's fixture ReplayLogCommandLine wrote it
  if (!csv)
    GTEST_SKIP() << "VISP_ACTIVE_REPLAY_CSV unset: configure with -DVISP_ACTIVE_CLI=.venv/bin/visp-active (make "
                    "cpp-test does) to compare with `visp-active replay examples/replay-log`";
  auto cli = readColumns(csv);
  ASSERT_EQ(cli["t"].size(), log.size()) << csv;
  const size_t n = log.pointCount;
  std::map<std::string, std::function<double(size_t)>> ours = {
      {"t", [&](size_t k) { return log.t[k]; }},
      {"period", [&](size_t k) { return log.period[k]; }},
      {"frame", [&](size_t k) { return log.frame[k]; }},
      {"phase", [&](size_t k) { return log.phase[k]; }},
      {"active", [&](size_t k) { return log.active[k]; }},
      {"indicator", [&](size_t k) { return log.indicator[k]; }},
      {"sigma2", [&](size_t k) { return log.sigmaSquared[k]; }},
      {"nu", [&](size_t k) { return log.nu[k]; }}};
  const char *twist[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (size_t i = 0; i < n; ++i) {
    ours["chi_hat_" + std::to_string(i)] = [&, i](size_t k) { return at(log.chiHat, n, k, i); };
    ours["chi_" + std::to_string(i)] = [&, i](size_t k) { return at(log.chi, n, k, i); };
  }
  for (size_t j = 0; j < 6; ++j) {
    ours[std::string("cmd_") + twist[j]] = [&, j](size_t k) { return at(log.command, 6, k, j); };
    ours[twist[j]] = [&, j](size_t k) { return at(log.twist, 6, k, j); };
  }
  ASSERT_EQ(cli.size(), ours.size()) << "the command line's columns are the log's";
  // the same doubles: replay.csv writes each as the shortest text that reads back as itself
  for (const auto &[name, value] : ours) {
    ASSERT_TRUE(cli.count(name)) << name;
    for (size_t k = 0; k < log.size(); ++k)
      ASSERT_TRUE(same(value(k), cli[name][k])) << name << " at period " << k << ": " << value(k) << " here, "
                                                << cli[name][k] << " in " << csv;
  }
}

TEST(SequenceLoad, ARecordedRunReadsBackAsTheRecorderKeptIt)
{
  Scenario sc;
  sc.duration = 0.3;
  sc.periodJitter = 0.3;
  sc.cameraLatency = 0.033;
  const fs::path dir = freshFolder("test_sequence_load", "recorded");
  auto recorder = std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 0));
  CaseSimulation sim(sc, Case::Active, nullptr, nullptr, recorder);
  ASSERT_EQ(sim.run().status, "completed");
  const Sequence kept = recorder->sequence(), read = Sequence::load(dir.string());
  expectSameRows(read, kept);
  EXPECT_EQ(read.folder, dir.string());
  // the desired features go through pixels: x = (u - u0) / px rounds once (half an ulp of each step)
  for (unsigned int i = 0; i < 8; ++i)
    EXPECT_NEAR(read.desiredFeatures[i], kept.desiredFeatures[i], 4e-16) << i;
  EXPECT_EQ(read.desiredDepths[0], kept.desiredDepths[0]);

  const fs::path copy = freshFolder("test_sequence_load", "saved");
  read.save(copy.string());
  const Sequence again = Sequence::load(copy.string());
  expectSameRows(again, read);
  expectSameMatrix(again.desiredDepths, read.desiredDepths, "desired depths");
}

TEST(SequenceLoad, SaveCopiesTheImagesAndReadsBackTheSameSequence)
{
  const Sequence seq = Sequence::load(kExampleLog);
  const fs::path copy = freshFolder("test_sequence_load", "images");
  seq.save(copy.string());
  const Sequence again = Sequence::load(copy.string());
  expectSameRows(again, seq);
  for (unsigned int k = 0; k < seq.frameCount(); k += 17)
    EXPECT_EQ(readText(copy / again.frameImage[k]), readText(fs::path(kExampleLog) / seq.frameImage[k])) << k;
  SequenceReplay a(seq, ServoSettings()), b(again, ServoSettings());
  EXPECT_EQ(a.run().chiHat, b.run().chiHat) << "the same pixels, the same estimates";
}

TEST(SequenceLoad, TheSpellingsOfTomlItTakesReadAsTheRecordersOwn)
{
  // The same header written as TOML allows: dotted and quoted keys, inline tables, literal strings,
  // underscores and exponents in numbers, comments, CRLF line ends and a byte-order mark.
  const fs::path dir = freshFolder("test_sequence_load", "spellings");
  fs::copy(kExampleLog, dir, fs::copy_options::recursive);
  const Sequence plain = Sequence::load(dir.string());
  writeText(dir / "sequence.toml",
            "\xef\xbb\xbfversion = 0x1 # hexadecimal\r\n"
            "units = { length = 'm', angle = \"rad\", \"time\" = 's', image = \"px\" }\r\n"
            "camera.px = 4e2\r\ncamera.'py' = 400\r\ncamera . u0 = +160.0\r\ncamera.v0 = 1_20\r\n"
            "[camera]\r\nwidth = 320\r\nheight = 2_40\r\nrate = 3.0e1\r\nlatency = 33e-3\r\n"
            "[target]\npoints = [\n  [-0.05, -0.05, 0.0],  # a comment inside the array\n  [0.05, -0.05, 0],\n"
            "  [0.05, 0.05, -0.0], [-0.05, 0.05, 0.0],\n]\n"
            "[\"desired\"]\nfeatures = [[120, 80], [200, 80], [200, 160], [120.0, 160.0]]\ndepths=[0.5,0.5,0.5,0.5]\n"
            "[ control ]\ndt = 1e-3\n");
  const Sequence spelled = Sequence::load(dir.string());
  expectSameRows(spelled, plain);
  expectSameMatrix(spelled.desiredFeatures, plain.desiredFeatures, "desired features");
  expectSameMatrix(spelled.desiredDepths, plain.desiredDepths, "desired depths");
  EXPECT_EQ(spelled.rate, plain.rate);
}

TEST(SequenceLoad, TheServosSettingsAreReadBackOrRefusedNamingTheKey)
{
  // [servo.*] holds ServoSettings::keyValues(): each read back as written; a key not among them, a
  // value of another kind or out of range is refused naming the key; one left out keeps its default.
  const fs::path dir = freshFolder("test_sequence_load", "servo");
  fs::copy(kExampleLog, dir, fs::copy_options::recursive);
  const std::string good = readText(dir / "sequence.toml");
  const std::string toml = (dir / "sequence.toml").string();
  EXPECT_FALSE(Sequence::load(dir.string()).servo.has_value()) << "examples/replay-log carries none";
  writeText(dir / "sequence.toml", good + "\n[servo.control]\nkp = 3\n[servo.active]\nexcitation = \"gradient\"\n");
  const Sequence read = Sequence::load(dir.string());
  ASSERT_TRUE(read.servo.has_value());
  EXPECT_EQ(read.servo->kp, 3.0);
  EXPECT_EQ(read.servo->excitation, ExcitationMode::Gradient);
  EXPECT_EQ(read.servo->kv, ServoSettings().kv) << "a key left out keeps its default";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[servo.control]\nkq = 1.0\n", "unknown key 'servo.control.kq'"},
      {"[servo.control]\nkp = \"fast\"\n", "key 'servo.control.kp': expected a number, got \"fast\""},
      {"[servo.switching]\nalign_when_inactive = 1\n", "key 'servo.switching.align_when_inactive': expected true or false"},
      {"[servo.active]\nexcitation = \"wild\"\n", "unknown excitation 'wild'"},
      {"[servo.control]\nkp = -1.0\n", "sequence.toml [servo]: control.kp"},
      {"[servo.control]\ndt = 0.002\n", "unknown key 'servo.control.dt'"},
  };
  for (const auto &[appended, message] : cases) {
    writeText(dir / "sequence.toml", good + "\n" + appended);
    const std::string err = loadError(dir);
    EXPECT_NE(err.find(message), std::string::npos) << appended << " -> " << err;
  }
}

TEST(SequenceLoad, WhatIsNotTomlOrNotOfTheSubsetIsRefusedNamingTheLine)
{
  const fs::path dir = freshFolder("test_sequence_load", "not-toml");
  fs::copy(kExampleLog, dir, fs::copy_options::recursive);
  const std::string good = readText(dir / "sequence.toml");
  const std::string toml = (dir / "sequence.toml").string();
  // (what is appended to the file, what the message must say after "sequence.toml: ")
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[camera\n", "not valid TOML: line 29, column 8: expected ']' at the end of the table header"},
      {"[control]\n", "not valid TOML: line 29, column 10: table [control] defined twice"},
      {"x = {a = 1}\n[control.x]\n", "line 30, column 12: table [control.x] defined twice"},
      {"dt = 2\n", "line 29, column 1: key 'control.dt' defined twice"},
      {"x = \"\"\"multi\"\"\"\n", "multi-line strings are not part of a recording's header"},
      {"x = 1979-05-27\n", "dates and times are not part of a recording's header"},
      {"[[frames]]\n", "arrays of tables ([[...]]) are not part of a recording's header"},
      {"x = [1, 2\n", "an array is not closed with ']'"},
      {"x = " + std::string(100, '[') + std::string(100, ']') + "\n", "nested too deeply"},
      {"x = 'open\n", "a string is not closed on its line"},
      {"x = 01\n", "a leading zero"},
      {"x = 1__0\n", "not a number: '1__0'"},
      {"x = 99999999999999999999\n", "beyond 64 bits"},
      {"x = 1 2\n", "expected the end of the line"},
      {"x = \"\\q\"\n", "unknown escape"},
      {"x = {a = 1,}\n", "a comma before '}'"},
      {"x = 1\n", "unknown key 'control.x'"},
      {"rate = 1e400\n", "key 'control.rate'"}, // an unknown key before its value is judged
  };
  for (const auto &[appended, message] : cases) {
    writeText(dir / "sequence.toml", good + appended);
    const std::string err = loadError(dir);
    EXPECT_EQ(err.rfind(toml + ": ", 0), 0u) << "the file first: " << err;
    EXPECT_NE(err.find(message), std::string::npos) << appended << " -> " << err;
  }
}

TEST(SequenceLoad, TheFilesArePathsOfTheirKindOrNamedAsNot)
{
  const fs::path dir = freshFolder("test_sequence_load", "files");
  fs::copy(kExampleLog, dir, fs::copy_options::recursive);
  EXPECT_NE(loadError(dir / "none").find("no such folder"), std::string::npos);
  EXPECT_NE(loadError(dir / "sequence.toml").find("not a folder"), std::string::npos);
  const fs::path frames = dir / "frames.csv";
  fs::rename(frames, dir / "frames.keep");
  ASSERT_EQ(::mkfifo(frames.c_str(), 0600), 0) << "a named pipe: opened without waiting for a writer";
  EXPECT_NE(loadError(dir).find(frames.string() + ": not a regular file"), std::string::npos) << loadError(dir);
  fs::remove(frames);
  fs::create_directory(frames);
  EXPECT_NE(loadError(dir).find(frames.string() + ": is a folder, not a CSV file"), std::string::npos);
  fs::remove(frames);
  fs::rename(dir / "frames.keep", frames);
  writeText(dir / "twists.csv", "stamp,vx,vy,vz,wx,wy,wz\n0,0,0,0,\"0,0\",0,0\n");
  EXPECT_NE(loadError(dir).find("twists.csv row 1: wx = '0,0' is not a number"), std::string::npos)
      << "a quoted cell holds its comma: " << loadError(dir);
  writeText(dir / "twists.csv", "stamp,vx,vy,vz,wx,wy,wz\n0,0,0,0,\"0,0,0\n");
  EXPECT_NE(loadError(dir).find("not a CSV file: line 2: a quoted cell is not closed"), std::string::npos)
      << loadError(dir);
  const std::string images = readText(dir / "frames.csv");
  fs::copy_file(fs::path(kExampleLog) / "twists.csv", dir / "twists.csv", fs::copy_options::overwrite_existing);
  writeText(dir / "frames.csv", "stamp,\"ima\"\"ge\"\n0,\"images/a\"\"b,c.png\"\n");
  EXPECT_NE(loadError(dir).find("header: unknown column 'ima\"ge'"), std::string::npos) << loadError(dir);
  writeText(dir / "frames.csv", "stamp,image\n0,\"images/a\"\"b,c.png\"\n");
  EXPECT_NE(loadError(dir).find("frames.csv row 1: image 'images/a\"b,c.png': no such file"), std::string::npos)
      << "a doubled quote is one: " << loadError(dir);
  writeText(dir / "frames.csv", images);
  const char nul[] = "stamp,vx,vy,vz,wx,wy,wz\n0,0,0\0,0,0,0,0\n"; // a NUL byte in a cell
  writeText(dir / "twists.csv", std::string(nul, sizeof nul - 1));
  EXPECT_NE(loadError(dir).find("a NUL byte on line 2"), std::string::npos) << loadError(dir);
}
