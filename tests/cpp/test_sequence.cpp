// Sequence (the recording in memory, its validator) and SequenceRecorder (the folder it writes).
#include <gtest/gtest.h>

#include "CsvText.h"
#include "TempFolder.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <visp_active/internal/Checks.h>
#include <visp_active/recording/SequenceRecorder.h>
#include <visp_active/internal/TargetPoints.h>

using namespace visp_active;
using visp_active_test::freshFolder;
using visp_active_test::lines;
using visp_active_test::numbers;
namespace fs = std::filesystem;

namespace
{
Sequence header()
{
  Sequence h;
  h.points = squareCorners(0.1);
  h.desiredFeatures = vpColVector({-0.1, -0.1, 0.1, -0.1, 0.1, 0.1, -0.1, 0.1});
  h.desiredDepths = vpColVector(4, 2.0);
  h.rate = 30;
  h.latency = 0.033;
  return h;
}

// A PNG's first 24 bytes (signature and IHDR): what Sequence::validate reads of an image.
void writePngHeader(const fs::path &file, unsigned int w, unsigned int h)
{
  const unsigned char bytes[24] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                   static_cast<unsigned char>(w >> 24), static_cast<unsigned char>(w >> 16),
                                   static_cast<unsigned char>(w >> 8), static_cast<unsigned char>(w),
                                   static_cast<unsigned char>(h >> 24), static_cast<unsigned char>(h >> 16),
                                   static_cast<unsigned char>(h >> 8), static_cast<unsigned char>(h)};
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char *>(bytes), 24);
}

// A valid corner sequence of three periods and two frames.
Sequence cornerSequence()
{
  Sequence q = header();
  q.periodStamp = vpColVector({0.0, 0.001, 0.002});
  q.period = vpColVector(3, 0.001);
  q.twist = vpMatrix(3, 6, 0.1);
  q.frameStamp = vpColVector({0.0, 0.001});
  q.frameArrival = vpColVector({0.033, 0.034});
  q.frameCorners = vpMatrix(2, 8, 300.0);
  return q;
}
} // namespace

TEST(SequenceRecorder, WritesEveryNumberAsTheShortestTextThatReadsBackAsItself)
{
  const fs::path dir = freshFolder("test_sequence", "exact");
  const Sequence h = header();
  SequenceRecorder recorder(dir.string(), h);
  const double awkward[3] = {0.1 + 0.2, 1.0 / 3.0, 5e-324}; // a rounded sum, a repeating fraction, a subnormal
  vpColVector u(6, 0.0), s = h.desiredFeatures;
  for (unsigned int k = 0; k < 3; ++k) {
    u[k] = awkward[k];
    s[k] = awkward[k];
    recorder.period(k * 0.001, 0.001, u);
    recorder.frame(k / h.rate, s); // a camera at its rate
  }
  vpHomogeneousMatrix cMo(0.05, -0.03, 0.65, 0.17, -0.26, 0.52);
  recorder.pose(0.0, cMo);
  recorder.close();
  EXPECT_THROW(recorder.period(1, 0.001, u), std::logic_error) << "closed: no more rows";

  const auto twists = lines(dir / "twists.csv");
  ASSERT_EQ(twists.size(), 4u);
  EXPECT_EQ(twists[0], "stamp,period,vx,vy,vz,wx,wy,wz");
  EXPECT_EQ(twists[1], "0,0.001,0.30000000000000004,0,0,0,0,0") << "Python's repr of each double";
  const Sequence back = recorder.sequence();
  for (unsigned int k = 0; k < 3; ++k) {
    const std::vector<double> row = numbers(twists[k + 1]);
    EXPECT_EQ(row[0], back.periodStamp[k]);
    EXPECT_EQ(row[2 + k], awkward[k]) << "read back, the same double";
  }
  const auto frames = lines(dir / "frames.csv");
  EXPECT_EQ(frames[0], "stamp,arrival,u_0,v_0,u_1,v_1,u_2,v_2,u_3,v_3");
  const std::vector<double> first = numbers(frames[1]);
  EXPECT_EQ(first[1], 0.0 + h.latency) << "the arrival, when not given: stamp + latency";
  EXPECT_EQ(first[2], h.px * awkward[0] + h.u0) << "the corners in pixels";
  EXPECT_EQ(back.frameCorners[0][0], first[2]) << "the sequence in memory holds what the file holds";
  const std::vector<double> pose = numbers(lines(dir / "poses.csv")[1]);
  EXPECT_EQ(pose[3], 0.65);
  EXPECT_NEAR(pose[6], 0.52, 1e-15) << "theta-u in rad";

  const auto toml = lines(dir / "sequence.toml");
  const auto has = [&](const std::string &line) { return std::find(toml.begin(), toml.end(), line) != toml.end(); };
  for (const char *line : {"version = 1", "[units]", "length = \"m\"", "angle = \"rad\"", "time = \"s\"",
                           "image = \"px\"", "px = 800.0", "width = 640", "latency = 0.033", "dt = 0.001",
                           "depths = [0.5, 0.5, 0.5, 0.5]"})
    EXPECT_TRUE(has(line)) << line;
  EXPECT_TRUE(has("points = [[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]"));
}

TEST(SequenceRecorder, WritesNumbersAsPythonsReprDoes)
{
  // Python's repr of each, but for an integral value's ".0": fixed from 1e-4 to 1e16, scientific outside
  const std::pair<double, const char *> cases[] = {{0.0005, "0.0005"}, {1e-05, "1e-05"}, {5e-324, "5e-324"},
                                                   {1e16, "1e+16"}, {123456789012345.67, "123456789012345.67"},
                                                   {0.1 + 0.2, "0.30000000000000004"}, {0.0, "0"}, {-2.5, "-2.5"}};
  for (const auto &[value, text] : cases)
    EXPECT_EQ(exactNumber(value), text);
}

TEST(SequenceRecorder, NamesItsImagesAndRefusesTheOtherKindOfFrame)
{
  const fs::path dir = freshFolder("test_sequence", "images");
  SequenceRecorder recorder(dir.string(), header(), SequenceRecorder::Frames::Images, false, "pgm");
  EXPECT_TRUE(fs::is_directory(fs::path(recorder.nextImagePath()).parent_path())) << "images/ of the folder being written";
  EXPECT_FALSE(fs::exists(dir)) << "published at close(), not before";
  EXPECT_EQ(recorder.nextImageName(), "images/000000.pgm");
  recorder.imageFrame(0.0, 0.05);
  EXPECT_EQ(recorder.nextImageName(), "images/000001.pgm");
  EXPECT_THROW(recorder.frame(0.1, header().desiredFeatures), std::invalid_argument);
  EXPECT_THROW(recorder.pose(0.1, vpHomogeneousMatrix()), std::logic_error) << "made without poses";
  recorder.period(0.0, 0, vpColVector(6, 0.0));
  // close() validates the recording as replay reads it: the caller never wrote the image
  try {
    recorder.close();
    ADD_FAILURE() << "close() accepted a frame whose image is missing";
  } catch (const std::invalid_argument &err) {
    EXPECT_NE(std::string(err.what()).find("frames.csv row 1: image 'images/000000.pgm': no such file"),
              std::string::npos)
        << err.what();
  }
  EXPECT_FALSE(recorder.isOpen());
  EXPECT_FALSE(fs::exists(dir)) << "refused at close(): not published";
  const fs::path written = fs::path(recorder.nextImagePath()).parent_path().parent_path(); // kept, and said where
  EXPECT_FALSE(fs::exists(written / "poses.csv"));
  ASSERT_EQ(lines(written / "frames.csv").size(), 2u);
  EXPECT_EQ(lines(written / "frames.csv")[1], "0,0.05,images/000000.pgm");
  EXPECT_EQ(recorder.sequence().frameImage, std::vector<std::string>{"images/000000.pgm"});
  EXPECT_THROW(SequenceRecorder(freshFolder("test_sequence", "jpeg").string(), header(),
                                SequenceRecorder::Frames::Images, true, "jpg"),
               std::invalid_argument);
}

TEST(SequenceRecorder, RefusesAtTheCallTheRowsReplayWouldRefuse)
{
  // One convention with ActiveServo::update(): a period of 0 is dt. What the validator refuses in
  // the file is refused at the call, and nothing is written; close() refuses what rows cannot show.
  const fs::path dir = freshFolder("test_sequence", "rows");
  const Sequence h = header();
  SequenceRecorder recorder(dir.string(), h);
  const vpColVector u(6, 0.0);
  recorder.period(0.0, 0, u);
  EXPECT_EQ(recorder.sequence().period[0], h.dt) << "0 reads as dt, as the servo reads it";
  auto refusal = [&](auto call) {
    try {
      call();
    } catch (const std::invalid_argument &err) {
      return std::string(err.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal([&] { recorder.period(h.dt, -h.dt, u); }).find("twists.csv row 2: period = -"), std::string::npos);
  EXPECT_NE(refusal([&] { recorder.period(0.0, h.dt, u); }).find("a duplicated row"), std::string::npos);
  EXPECT_NE(refusal([&] { recorder.period(2 * h.dt, h.dt, u); }).find("the stamps are"), std::string::npos);
  vpColVector bad = u;
  bad[4] = NAN;
  EXPECT_NE(refusal([&] { recorder.period(h.dt, h.dt, bad); }).find("wy = nan is not finite"), std::string::npos);
  EXPECT_NE(refusal([&] { recorder.frame(0.0, h.desiredFeatures, -1.0); }).find("before its exposure"),
            std::string::npos);
  EXPECT_EQ(recorder.sequence().periodCount(), 1u) << "nothing refused was recorded";
  EXPECT_EQ(recorder.sequence().frameCount(), 0u);
  EXPECT_NE(refusal([&] { recorder.close(); }).find("frames.csv: no rows"), std::string::npos)
      << "a recording without a frame is refused at close()";
  const fs::path written = fs::path(recorder.nextImagePath()).parent_path().parent_path(); // unpublished, kept
  EXPECT_EQ(lines(written / "twists.csv").size(), 2u) << "the header and the one row";
}

TEST(SequenceRecorder, RefusesAHeaderTheValidatorRefuses)
{
  Sequence h = header();
  h.dt = 0;
  EXPECT_THROW(SequenceRecorder(freshFolder("test_sequence", "bad").string(), h), std::invalid_argument);
  EXPECT_FALSE(fs::exists(freshFolder("test_sequence", "bad"))) << "nothing made for a refused header";
  EXPECT_THROW(SequenceRecorder((freshFolder("test_sequence", "x") / "no" / "parent").string(), header()),
               std::system_error);
}

TEST(Sequence, ValidatesAGoodSequenceAndConvertsItsCorners)
{
  const Sequence q = cornerSequence();
  EXPECT_NO_THROW(q.validate());
  vpColVector s;
  q.frameFeatures(1, s);
  ASSERT_EQ(s.size(), 8u);
  EXPECT_EQ(s[0], (300.0 - q.u0) / q.px);
  EXPECT_EQ(s[1], (300.0 - q.v0) / q.py);
}

// One row per kind of malformed content: what is changed, and what the message must say.
TEST(Sequence, RefusesEachKindOfMalformedContentNamingTheFileAndRow)
{
  const fs::path dir = freshFolder("test_sequence", "validate");
  fs::create_directories(dir / "images");
  writePngHeader(dir / "images" / "good.png", 640, 480);
  writePngHeader(dir / "images" / "small.png", 320, 240);
  std::ofstream(dir / "images" / "text.png") << "not an image at all, longer than a header";
  std::ofstream(dir / "images" / "gray.pgm") << "P5\n# a comment\n640 480\n255\n";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Kind {
    const char *name;
    std::function<void(Sequence &)> change;
    const char *message;
  };
  const std::vector<Kind> kinds = {
      {"a duplicated period stamp", [](Sequence &q) { q.periodStamp[2] = q.periodStamp[1]; },
       "twists.csv row 3: stamp 0.001 s is the same as row 2's: a duplicated row"},
      {"a period stamp back in time", [](Sequence &q) { q.periodStamp[2] = 0.0005; }, "twists.csv row 3: stamp"},
      {"NaN in a twist", [nan](Sequence &q) { q.twist[1][4] = nan; }, "twists.csv row 2: wy = nan is not finite"},
      {"a negative period", [](Sequence &q) { q.period[1] = -0.001; }, "twists.csv row 2: period = -0.001 s is not"},
      {"a period that is not the stamps' difference", [](Sequence &q) { q.period[1] = 0.002; },
       "twists.csv row 2: period = 0.002 s, but the stamps are"},
      {"no period at all", [](Sequence &q) { q.periodStamp = q.period = vpColVector(); q.twist = vpMatrix(); },
       "twists.csv: no rows"},
      {"a frame stamp back in time", [](Sequence &q) { q.frameStamp[1] = -0.5; }, "frames.csv row 2: stamp"},
      {"a frame before the first period",
       [](Sequence &q) {
         q.periodStamp += vpColVector(3, 0.01);
         q.frameArrival += vpColVector(2, 0.01);
       },
       "frames.csv row 1: stamp 0 s is before the first control period"},
      {"an arrival before its exposure", [](Sequence &q) { q.frameArrival[0] = -1; },
       "frames.csv row 1: arrival -1 s is before its exposure"},
      {"an infinite corner", [](Sequence &q) { q.frameCorners[1][3] = INFINITY; }, "frames.csv row 2: a coordinate"},
      {"corners of another point count", [](Sequence &q) { q.frameCorners.resize(2, 6); }, "frames.csv: 2 frames of 4"},
      {"no frame", [](Sequence &q) { q.frameStamp = q.frameArrival = vpColVector(); q.frameCorners = vpMatrix(); },
       "frames.csv: no rows"},
      {"an image that does not exist", [](Sequence &q) { q.frameImage = {"images/good.png", "images/gone.png"}; },
       "frames.csv row 2: image 'images/gone.png': no such file"},
      {"a text file as an image", [](Sequence &q) { q.frameImage = {"images/text.png", "images/good.png"}; },
       "frames.csv row 1: image 'images/text.png': not a PNG or PGM file"},
      {"an image of another size", [](Sequence &q) { q.frameImage = {"images/good.png", "images/small.png"}; },
       "frames.csv row 2: image 'images/small.png' is 320x240 pixels, the camera's are 640x480"},
      {"an image outside the folder", [](Sequence &q) { q.frameImage = {"../good.png", "images/good.png"}; },
       "frames.csv row 1: image '../good.png': not a name inside"},
      {"a NaN pose",
       [nan](Sequence &q) {
         q.poseStamp = vpColVector(1, 0.0);
         q.pose = vpMatrix(1, 6, 0.0);
         q.pose[0][2] = nan;
       },
       "poses.csv row 1: tz = nan"},
      {"a pose of 5 columns", [](Sequence &q) { q.poseStamp = vpColVector(1, 0.0); q.pose = vpMatrix(1, 5, 0.0); },
       "poses.csv: 1 stamps and 1 x 5 poses"},
      {"two points", [](Sequence &q) { q.points.resize(2, 3); }, "sequence.toml target.points: at least 3 points"},
      {"no focal length", [](Sequence &q) { q.px = 0; }, "sequence.toml camera.px must be a positive"},
      {"a camera faster than the loop", [](Sequence &q) { q.rate = 2000; }, "camera.rate = 2000 frames/s is faster"},
      {"a negative latency", [](Sequence &q) { q.latency = -0.01; }, "camera.latency must be >= 0 s"},
      {"desired features of 3 points", [](Sequence &q) { q.desiredFeatures.resize(6); }, "desired.features: 4 points"},
      {"a desired depth behind the camera", [](Sequence &q) { q.desiredDepths[2] = -1; }, "desired.depths: point 2"},
  };
  for (const Kind &kind : kinds) {
    Sequence q = cornerSequence();
    q.folder = dir.string();
    kind.change(q);
    if (!q.frameImage.empty())
      q.frameCorners = vpMatrix();
    try {
      q.validate();
      ADD_FAILURE() << kind.name << ": accepted";
    } catch (const std::invalid_argument &err) {
      EXPECT_NE(std::string(err.what()).find(kind.message), std::string::npos)
          << kind.name << ": " << err.what() << "\n  expected: " << kind.message;
    }
  }
  Sequence pgm = cornerSequence();
  pgm.folder = dir.string();
  pgm.frameImage = {"images/gray.pgm", "images/good.png"};
  pgm.frameCorners = vpMatrix();
  EXPECT_NO_THROW(pgm.validate()) << "a PGM header with a comment, and a PNG";
}
