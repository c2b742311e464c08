// visp-active-demo: the paper's cases in image mode, in a ViSP window where a display exists.
//
//   visp-active-demo [--case 1|2|3|4|all] [--robot free_camera|viper850|afma6] [--rate HZ] [--duration S]
//                    [--initial-pose TX TY TZ RX RY RZ] [--save DIR] [--save-every N] [--texture PNG]
//                    [--no-display]
//
// With a display (DISPLAY set): the camera image with the detected (red) and desired (green) corners
// in a vpDisplayX window, and nu(t), |z(t)| live in a vpPlot. With --save DIR the annotated frames
// are written as PNG (DIR/case<c>_<frame>.png), with or without a display.
// Exit status: 0 when every case completed, 1 when one ended early, 2 on bad arguments, 3 when a
// frame could not be written (a full or read-only disk): what it says it wrote, it wrote.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpImageDraw.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/gui/vpDisplayX.h>
#include <visp3/gui/vpPlot.h>
#include <visp3/io/vpImageIo.h>

#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/vision/ImageSensor.h>

namespace fs = std::filesystem;
using namespace visp_active;

namespace
{
struct Options {
  std::vector<Case> cases{Case::Active, Case::Observer, Case::Constant, Case::Truth};
  double rate = 60, duration = 12;
  std::vector<double> pose;
  std::string save, texture;
  RobotKind robot = RobotKind::FreeCamera;
  unsigned int saveEvery = 6;
  bool display = true;
};

const char *const kUsage =
    "usage: visp-active-demo [--case 1|2|3|4|all] [--robot free_camera|viper850|afma6] [--rate HZ] [--duration S]\n"
    "       [--initial-pose TX TY TZ RX RY RZ] [--save DIR] [--save-every N] [--texture PNG] [--no-display]\n";

const char *const kHelp =
    "The paper's cases in image mode: the rendered AprilTag, ViSP's detector, the 1 kHz control loop.\n\n"
    "  --case C           1 active, 2 observer, 3 constant, 4 truth, or all (default all)\n"
    "  --robot R          free_camera (default), viper850 or afma6 (ViSP's Viper 850 arm or Afma6 gantry,\n"
    "                     camera eye-in-hand)\n"
    "  --rate HZ          camera frames per second, up to the 1000 of the control loop (default 60)\n"
    "  --duration S       seconds per case, up to 1e5 (default 12)\n"
    "  --initial-pose ... cMo: TX TY TZ in metres, RX RY RZ theta-u in degrees\n"
    "  --save DIR         write the annotated frames as DIR/case<c>_<frame>.png\n"
    "  --save-every N     every N-th frame, N from 1 to 1000000 (default 6)\n"
    "  --texture PNG      the tag texture (default: the one installed with the package)\n"
    "  --no-display       no window even where a display exists\n"
    "  --help             this text\n\n"
    "Exit status: 0 when every case completed, 1 when one ended early, 2 on bad arguments.\n";

[[noreturn]] void usage(const std::string &error)
{
  std::cerr << "visp-active-demo: " << error << "\n" << kUsage;
  std::exit(2);
}

double number(const char *text, const std::string &flag)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    usage(flag + ": not a finite number: '" + text + "'");
  return value;
}

/*! A whole number of flag in [low, high]. */
long whole(const char *text, const std::string &flag, long low, long high)
{
  const double value = number(text, flag);
  if (value != std::floor(value) || value < low || value > high)
    usage(flag + ": expected a whole number from " + std::to_string(low) + " to " + std::to_string(high) + ", got '" +
          text + "'");
  return static_cast<long>(value);
}

/*! A number of flag in (0, high]. */
double positive(const char *text, const std::string &flag, double high)
{
  const double value = number(text, flag);
  if (!(value > 0 && value <= high)) {
    std::ostringstream msg;
    msg << flag << ": expected a number in (0, " << high << "], got '" << text << "'";
    usage(msg.str());
  }
  return value;
}

/*! --save DIR: a folder, created if missing; refused before anything runs otherwise. */
void prepareSaveFolder(const std::string &dir)
{
  std::error_code ec;
  if (dir.empty())
    usage("--save: an empty path; give a folder");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    usage("--save " + dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec)
    usage("--save " + dir + ": cannot create it: " + ec.message());
  const fs::path probe = fs::path(dir) / ".visp-active-demo-probe";
  std::ofstream(probe.string()).put('\n');
  if (!fs::exists(probe, ec))
    usage("--save " + dir + ": cannot write there");
  fs::remove(probe, ec);
}

/*! --texture: an existing, non-empty image file ViSP can read. */
void checkTexture(const std::string &path)
{
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0)
    usage("--texture " + path + ": not a non-empty file");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  const std::vector<std::string> known = {".png", ".pgm", ".ppm", ".jpg", ".jpeg", ".bmp"};
  if (std::find(known.begin(), known.end(), ext) == known.end())
    usage("--texture " + path + ": not an image file (expected .png, .pgm, .ppm, .jpg, .jpeg or .bmp)");
  try {
    vpImage<unsigned char> I;
    vpImageIo::read(I, path);
    if (I.getWidth() < 12 || I.getHeight() < 12)
      usage("--texture " + path + ": an image too small to be the tag texture");
  } catch (const std::exception &e) {
    usage("--texture " + path + ": not an image ViSP can read (" + e.what() + ")");
  }
}

/*! The tag texture: --texture, $VISP_ACTIVE_TEXTURE, <bin>/../share/visp_active, the source tree. */
std::string findTexture(const std::string &given, const char *argv0)
{
  std::vector<fs::path> candidates;
  if (!given.empty())
    return given;
  if (const char *env = std::getenv("VISP_ACTIVE_TEXTURE"))
    candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (!ec)
    candidates.push_back(exe.parent_path().parent_path() / "share" / "visp_active" / "tag36h11_0.png");
  candidates.emplace_back(fs::path(VISP_ACTIVE_SOURCE_DATA_DIR) / "tag36h11_0.png");
  for (const auto &c : candidates)
    if (fs::exists(c))
      return c.string();
  (void)argv0;
  usage("cannot find the tag texture tag36h11_0.png: give --texture PATH");
}

Options parse(int argc, char **argv)
{
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const std::string &flag) -> const char * {
      if (i + 1 >= argc)
        usage(flag + " needs a value");
      return argv[++i];
    };
    if (a == "--case") {
      const std::string v = next(a);
      if (v == "all")
        continue;
      o.cases = {static_cast<Case>(whole(v.c_str(), a, 1, 4))};
    } else if (a == "--robot") {
      try {
        o.robot = robotKindFromName(next(a));
      } catch (const std::invalid_argument &e) {
        usage(std::string("--robot: ") + e.what());
      }
    } else if (a == "--rate") {
      o.rate = positive(next(a), a, 1000); // frames fall on the 1 kHz control steps
    } else if (a == "--duration") {
      o.duration = positive(next(a), a, 1e5);
    } else if (a == "--initial-pose") {
      for (int k = 0; k < 6; ++k)
        o.pose.push_back(number(next(a), a));
    } else if (a == "--save") {
      o.save = next(a);
    } else if (a == "--save-every") {
      o.saveEvery = static_cast<unsigned int>(whole(next(a), a, 1, 1000000));
    } else if (a == "--texture") {
      o.texture = next(a);
    } else if (a == "--no-display") {
      o.display = false;
    } else if (a == "--help" || a == "-h") {
      std::cout << kUsage << "\n" << kHelp;
      std::exit(0);
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  o.texture = findTexture(o.texture, argv[0]);
  checkTexture(o.texture);
  if (!o.save.empty() || std::find(argv + 1, argv + argc, std::string("--save")) != argv + argc)
    prepareSaveFolder(o.save);
  return o;
}

/*! The frame in colour with the desired (green crosses) and detected (red circles) corners. */
void annotate(const vpImage<unsigned char> &grey, const std::vector<vpImagePoint> &detected,
              const std::vector<vpImagePoint> &desired, vpImage<vpRGBa> &out)
{
  vpImageConvert::convert(grey, out);
  for (const auto &p : desired)
    vpImageDraw::drawCross(out, p, 14, vpColor::green, 2);
  for (const auto &p : detected)
    vpImageDraw::drawCircle(out, p, 7, vpColor::red, 2);
}
/*! Writes the frame and reads it back: true only when the file holds the whole image (a full disk
    can leave a cut PNG without ViSP saying so). */
bool writeFrame(const vpImage<vpRGBa> &view, const std::string &path)
{
  try {
    vpImageIo::write(view, path);
    vpImage<vpRGBa> back;
    vpImageIo::read(back, path);
    return back.getWidth() == view.getWidth() && back.getHeight() == view.getHeight();
  } catch (const std::exception &) {
    return false;
  }
}

} // namespace

int main(int argc, char **argv)
{
  const Options opt = parse(argc, argv);
  Scenario sc;
  sc.duration = opt.duration;
  sc.robot.kind = opt.robot;
  if (!opt.pose.empty())
    sc.cMo = Scenario::poseFromDegrees(opt.pose[0], opt.pose[1], opt.pose[2], opt.pose[3], opt.pose[4], opt.pose[5]);
  ImageSettings settings;
  settings.texture = opt.texture;
  settings.rate = opt.rate;

  bool display = opt.display && std::getenv("DISPLAY") && *std::getenv("DISPLAY");
  vpImage<vpRGBa> view(sc.camera.height, sc.camera.width);
  std::unique_ptr<vpDisplayX> window;
  std::unique_ptr<vpPlot> plot;
  if (display) {
    try {
      window = std::make_unique<vpDisplayX>(view, 0, 0, "visp-active: camera");
      plot = std::make_unique<vpPlot>(2, 500, 500, static_cast<int>(sc.camera.width) + 20, 0, "visp-active");
      plot->initGraph(0, 4);
      plot->initGraph(1, 4);
      plot->setTitle(0, "nu = |s - s*|");
      plot->setTitle(1, "|z| = |chi - chi_hat|");
      const vpColor colors[4] = {vpColor::blue, vpColor::red, vpColor::green, vpColor::black};
      for (unsigned int g = 0; g < 2; ++g)
        for (unsigned int c = 0; c < 4; ++c)
          plot->setColor(g, c, colors[c]);
    } catch (const std::exception &e) {
      std::cerr << "visp-active-demo: no display (" << e.what() << "), running headless\n";
      window.reset();
      plot.reset();
      display = false;
    }
  }

  int exitCode = 0;
  for (Case c : opt.cases) {
    std::shared_ptr<ImageSensor> sensor;
    std::unique_ptr<CaseSimulation> sim;
    try {
      sensor = std::make_shared<ImageSensor>(settings, sc.camera, sc.points);
      sim = std::make_unique<CaseSimulation>(sc, c, sensor);
    } catch (const std::exception &e) {
      usage(e.what());
    }
    std::vector<vpImagePoint> desired;
    for (unsigned int i = 0; i < 4; ++i) {
      vpImagePoint p;
      vpMeterPixelConversion::convertPoint(sc.camera.parameters(), sim->desiredFeatures()[2 * i],
                                           sim->desiredFeatures()[2 * i + 1], p);
      desired.push_back(p);
    }
    unsigned int frame = 0, saved = 0;
    const unsigned int curve = static_cast<unsigned int>(c) - 1;
    unsigned int framesBefore = 0;
    for (bool running = true; running;) {
      running = sim->step(); // the last step, which ends the run, may take a frame too
      if (sensor->frames() == framesBefore)
        continue; // no new frame at this step
      framesBefore = sensor->frames();
      const CaseLog &log = sim->log();
      annotate(sensor->image(), sensor->corners(), desired, view);
      if (display) {
        vpDisplay::display(view);
        std::ostringstream text;
        text << "case " << static_cast<int>(c) << " (" << caseName(c) << ")  t = " << std::fixed
             << std::setprecision(2) << log.t.back() << " s  " << phaseName(static_cast<Phase>(log.phase.back()))
             << (log.active.back() ? "  active" : "");
        vpDisplay::displayText(view, 15, 10, text.str(), vpColor::yellow);
        vpDisplay::flush(view);
        plot->plot(0, curve, log.t.back(), log.nu.back());
        plot->plot(1, curve, log.t.back(), log.zNorm.back());
      }
      if (!opt.save.empty() && frame % opt.saveEvery == 0) {
        std::ostringstream name;
        name << "case" << static_cast<int>(c) << "_" << std::setw(5) << std::setfill('0') << frame << ".png";
        const std::string path = (fs::path(opt.save) / name.str()).string();
        if (!writeFrame(view, path)) {
          std::cerr << "visp-active-demo: cannot write " << path << " (a full or read-only disk?); " << saved
                    << " frames of case " << static_cast<int>(c) << " were written before it\n";
          return 3;
        }
        ++saved;
      }
      ++frame;
    }
    const CaseLog &log = sim->log();
    std::cout << "case " << static_cast<int>(c) << " " << caseName(c) << ": " << log.status << ", t = " << log.t.back()
              << " s, nu " << log.nu.front() << " -> " << log.nu.back() << ", |z| " << log.zNorm.front() << " -> "
              << log.zNorm.back() << ", " << sensor->frames() << " frames";
    if (!opt.save.empty())
      std::cout << ", " << saved << " written to " << opt.save;
    std::cout << (log.message.empty() ? "" : "\n  " + log.message) << "\n";
    if (log.status != "completed")
      exitCode = 1;
  }
  return exitCode;
}
