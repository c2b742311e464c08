// How a recording's files are touched (the recording component's one layer, RecordingFile.h):
// every read from the folder down without following a link, regular files only and bounded
// before anything is allocated; every write in a folder of the recorder's own, published whole at
// close() with complete.toml last. Each test puts the hostile thing at every path the layer touches.
#include <gtest/gtest.h>

#include "RecordingHeader.h"
#include "TempFolder.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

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

// Every path a read of the example log touches, relative to its folder ("" is the folder itself).
std::vector<std::string> pathsOfTheLog()
{
  return {"", "images", "sequence.toml", "frames.csv", "twists.csv", "poses.csv", "complete.toml",
          "images/000000.png", "images/000045.png"};
}

std::string textOf(const fs::path &file)
{
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The message of what \p f throws (std::invalid_argument expected), "" when it does not throw.
template <typename F> std::string refusal(F f)
{
  try {
    f();
  } catch (const std::invalid_argument &e) {
    return e.what();
  }
  return "";
}

// A copy of the example log at \p dir, by its own writer (a complete recording of ours).
void copyOfTheLog(const fs::path &dir) { Sequence::load(kExampleLog).save(dir.string()); }

// Replaces \p at by \p make(at) after moving it to \p outside (so that the link, if followed, finds
// the same bytes there: what is refused is the link, not what it points to).
void moveOutAndLink(const fs::path &at, const fs::path &outside)
{
  fs::rename(at, outside);
  fs::create_symlink(outside, at);
}

long peakResidentMb()
{
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;
}

// A short corner recording of the default scenario's case 1, closed: its folder complete.
void recordARun(const fs::path &dir, double duration = 0.05)
{
  Scenario sc;
  sc.duration = duration;
  auto recorder = std::make_shared<SequenceRecorder>(dir.string(), headerOf(sc, 0));
  CaseSimulation sim(sc, Case::Active, nullptr, nullptr, recorder);
  ASSERT_EQ(sim.run().status, "completed");
}
} // namespace

TEST(RecordingFiles, ALinkAtAnyPathAReadTouchesIsRefusedAndNothingOutsideIsRead)
{
  for (const std::string &name : pathsOfTheLog()) {
    const fs::path dir = freshFolder("test_recording_files", "linked"), outside = freshFolder("test_recording_files", "outside");
    copyOfTheLog(dir);
    fs::path target = dir;
    if (name.empty()) { // the folder itself: the recording named through a link
      fs::rename(dir, outside);
      fs::create_symlink(outside, dir);
    } else {
      moveOutAndLink(dir / name, outside);
    }
    const std::string message = refusal([&] { Sequence::load(target.string()); });
    EXPECT_NE(message.find("symbolic link"), std::string::npos) << name << ": " << message;
    EXPECT_NE(message.find(name.empty() ? dir.string() : name), std::string::npos) << "names it: " << message;
    fs::remove_all(dir); // the link itself, or the folder
    fs::remove_all(outside);
  }
}

TEST(RecordingFiles, AnImageReplacedByALinkAfterValidationIsNotReadByTheReplay)
{
  const fs::path dir = freshFolder("test_recording_files", "swapped"), outside = freshFolder("test_recording_files", "elsewhere");
  copyOfTheLog(dir);
  const Sequence seq = Sequence::load(dir.string());
  moveOutAndLink(dir / "images/000003.png", outside);
  const std::string message = refusal([&] { SequenceReplay(seq, ServoSettings()).run(); });
  EXPECT_NE(message.find("symbolic link"), std::string::npos) << message;
  EXPECT_NE(message.find("frames.csv row 4: image 'images/000003.png'"), std::string::npos) << message;
}

TEST(RecordingFiles, APipeADeviceOrA3GbSparseFileInPlaceOfEachFileIsRefusedWithinBoundedTimeAndMemory)
{
  const fs::path dir = freshFolder("test_recording_files", "special");
  copyOfTheLog(dir);
  const std::string keep = (dir.parent_path() / "kept").string();
  for (const std::string &name : pathsOfTheLog()) {
    if (name.empty() || name == "images")
      continue;
    const fs::path file = dir / name;
    fs::rename(file, keep);
    const struct {
      const char *kind, *expected;
    } specials[3] = {{"pipe", "not a regular file"}, {"device", "not a regular file"}, {"sparse", "larger than"}};
    for (const auto &special : specials) {
      bool made = false;
      if (std::string(special.kind) == "pipe")
        made = ::mkfifo(file.c_str(), 0644) == 0;
      else if (std::string(special.kind) == "device") // /dev/zero's numbers: endless bytes if it were read
        made = ::mknod(file.c_str(), S_IFCHR | 0644, makedev(1, 5)) == 0;
      else
        made = std::ofstream(file).good() && ::truncate(file.c_str(), 3LL << 30) == 0;
      if (!made) { // mknod needs CAP_MKNOD: said, not hidden
        ADD_FAILURE() << "could not make a " << special.kind << " at " << file << ": " << std::strerror(errno);
        continue;
      }
      const auto start = std::chrono::steady_clock::now();
      const std::string message = refusal([&] { Sequence::load(dir.string()); });
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_NE(message.find(special.expected), std::string::npos) << name << " as a " << special.kind << ": " << message;
      EXPECT_NE(message.find(name), std::string::npos) << "names the file: " << message;
      EXPECT_LT(seconds, 5.0) << "a bound on a hang, not a speed target: " << name << " as a " << special.kind;
      fs::remove(file);
    }
    fs::rename(keep, file);
  }
  EXPECT_LT(peakResidentMb(), 512) << "no file was read whole: the caps come before any allocation";
}

TEST(RecordingFiles, ARecordingWithoutItsMarkerOrWithFewerRowsThanItSaysIsRefusedAsPartial)
{
  const fs::path dir = freshFolder("test_recording_files", "partial");
  recordARun(dir);
  ASSERT_NO_THROW(Sequence::load(dir.string()));
  const std::string marker = textOf(dir / "complete.toml");
  fs::remove(dir / "complete.toml");
  std::string message = refusal([&] { Sequence::load(dir.string()); });
  EXPECT_NE(message.find("complete.toml: missing: a partial recording"), std::string::npos) << message;

  // twists.csv cut at a row's end, as a crash between two writes leaves it: valid, and short
  std::ofstream(dir / "complete.toml") << marker;
  std::string twists = textOf(dir / "twists.csv");
  twists.erase(twists.rfind('\n', twists.size() - 2) + 1);
  std::ofstream(dir / "twists.csv", std::ios::trunc) << twists;
  message = refusal([&] { Sequence::load(dir.string()); });
  EXPECT_NE(message.find("periods = "), std::string::npos) << message;
  EXPECT_NE(message.find("partial or edited"), std::string::npos) << message;
}

TEST(RecordingFiles, TheRecorderWritesNothingWhereSomethingElseIsAndPublishesOnlyAtClose)
{
  Scenario sc;
  const fs::path parent = freshFolder("test_recording_files", "writes");
  fs::create_directories(parent);
  const fs::path outside = parent / "outside";
  fs::create_directories(outside);
  std::ofstream(outside / "twists.csv") << "a user's file\n";

  // a link for the folder, a user's file in it, a partial recording: refused at construction, untouched
  fs::create_symlink(outside, parent / "link");
  fs::create_directories(parent / "users");
  std::ofstream(parent / "users" / "notes.txt") << "keep me\n";
  const fs::path partial = parent / "partial";
  recordARun(partial);
  fs::remove(partial / "complete.toml");
  for (const fs::path &where : {parent / "link", parent / "users", partial, outside / "twists.csv"}) {
    const std::string message = refusal([&] { SequenceRecorder(where.string(), headerOf(sc, 0)); });
    EXPECT_FALSE(message.empty()) << where;
    EXPECT_NE(message.find(where.string()), std::string::npos) << message;
  }
  EXPECT_EQ(textOf(outside / "twists.csv"), "a user's file\n");
  EXPECT_EQ(textOf(parent / "users" / "notes.txt"), "keep me\n");
  EXPECT_TRUE(fs::exists(partial / "twists.csv"));

  // a complete recording is replaced, but only at close(): until then it is whole
  const fs::path done = parent / "done";
  recordARun(done);
  const std::string before = textOf(done / "twists.csv");
  {
    SequenceRecorder recorder(done.string(), headerOf(sc, 0));
    recorder.period(0, sc.dt, vpColVector(6, 0.0));
    EXPECT_EQ(textOf(done / "twists.csv"), before) << "the old recording stays whole while the new one is written";
  } // destroyed unclosed: partial, never published
  EXPECT_EQ(textOf(done / "twists.csv"), before);
  EXPECT_NO_THROW(Sequence::load(done.string()));
  for (const auto &entry : fs::directory_iterator(parent)) // the unclosed one, beside it: refused as partial
    if (entry.path().filename().string().rfind(".done.rec-", 0) == 0) {
      const std::string message = refusal([&] { Sequence::load(entry.path().string()); });
      EXPECT_NE(message.find("a partial recording"), std::string::npos) << message;
    }
  recordARun(done, 0.03);
  EXPECT_NE(textOf(done / "twists.csv"), before) << "closed: the new recording replaced the complete one";
  EXPECT_NO_THROW(Sequence::load(done.string()));
}

TEST(RecordingFiles, ADiscardedRecordingLeavesNothingAndARunWithoutAPeriodRecordsNothing)
{
  Scenario sc;
  const fs::path parent = freshFolder("test_recording_files", "discard");
  fs::create_directories(parent);
  {
    SequenceRecorder recorder((parent / "rec").string(), headerOf(sc, 0));
    recorder.period(0, sc.dt, vpColVector(6, 0.0));
    recorder.discard();
    EXPECT_FALSE(recorder.isOpen());
    EXPECT_THROW(recorder.period(sc.dt, sc.dt, vpColVector(6, 0.0)), std::logic_error) << "discarded: no more rows";
  }
  EXPECT_TRUE(fs::is_empty(parent)) << "neither the recording nor its staging folder is left";

  // an arm at a pose it cannot reach: the run ends before its first period, and records nothing
  sc.robot.kind = RobotKind::Viper850;
  sc.cMo = vpHomogeneousMatrix(0, 0, 3.5, 0, 0, 0);
  auto recorder = std::make_shared<SequenceRecorder>((parent / "arm").string(), headerOf(sc, 0));
  CaseSimulation sim(sc, Case::Active, nullptr, nullptr, recorder);
  sim.run();
  EXPECT_EQ(sim.log().status, "unreachable");
  EXPECT_EQ(recorder->periodCount(), 0u);
  EXPECT_FALSE(recorder->isOpen());
  EXPECT_TRUE(fs::is_empty(parent)) << "no recording a replay would refuse";
}
