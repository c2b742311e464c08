// servo-camera: ViSP's simulated free camera (vpSimulatorCamera) and four point features
// (vpFeaturePoint) servoed by visp_active::ActiveServo, the paper's case 1 on the default scenario.
//
//   servo-camera [--csv FILE] [--record DIR]
//
// Prints its figures; --csv writes one row per control period: t, cMo (tx, ty, tz, theta-u), u (6),
// nu, |z|; --record records the run as a sequence (visp_active::SequenceRecorder, docs/recordings.md)
// that `visp-active replay DIR` replays. Exit status 0 when it converged (nu_final <= 1e-4 nu0), 1
// otherwise, 2 for bad arguments.
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <visp3/core/vpPoint.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpTime.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/recording/SequenceRecorder.h>

int main(int argc, char **argv)
{
  const char *csvPath = nullptr, *recordPath = nullptr;
  for (int a = 1; a < argc; a += 2) {
    const char *&option = std::strcmp(argv[a], "--csv") == 0 ? csvPath : recordPath;
    if ((std::strcmp(argv[a], "--csv") != 0 && std::strcmp(argv[a], "--record") != 0) || a + 1 == argc || option) {
      std::cerr << "usage: servo-camera [--csv FILE] [--record DIR]\n";
      return 2;
    }
    option = argv[a + 1];
  }
  // The target: a 0.10 m square; the desired pose 0.5 m in front, the initial one off and turned.
  std::vector<vpPoint> points = {vpPoint(-0.05, -0.05, 0), vpPoint(0.05, -0.05, 0), vpPoint(0.05, 0.05, 0),
                                 vpPoint(-0.05, 0.05, 0)};
  const vpHomogeneousMatrix cdMo(0, 0, 0.5, 0, 0, 0);
  const vpHomogeneousMatrix cMo0(0.05, -0.03, 0.65, vpMath::rad(10), vpMath::rad(-15), vpMath::rad(30));
  std::vector<vpFeaturePoint> desired(points.size()), current(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    points[i].track(cdMo);
    vpFeatureBuilder::create(desired[i], points[i]); // x*, y*, Z*
  }

  const visp_active::ServoSettings settings; // the defaults of data/paper.toml
  visp_active::ActiveServo servo(desired, visp_active::ControlLaw::Active, visp_active::DepthSource::Observer,
                                 settings);
  vpSimulatorCamera robot; // the world frame is the target's
  robot.setSamplingTime(settings.dt);
  robot.setPosition(cMo0.inverse());
  vpColVector vMax(6, 2.0); // vpSimulatorCamera saturates at 1 m/s and 90 deg/s by default
  robot.setMaxTranslationVelocity(vMax[0]);
  robot.setMaxRotationVelocity(vMax[3]);

  std::unique_ptr<visp_active::SequenceRecorder> recorder;
  vpColVector s(2 * static_cast<unsigned int>(points.size()));
  if (recordPath) { // the header: ViSP's default camera for the pixels, the target, s* and Z*, the period, the servo
    visp_active::Sequence header;
    header.points.resize(static_cast<unsigned int>(points.size()), 3);
    header.desiredFeatures.resize(2 * static_cast<unsigned int>(points.size()));
    header.desiredDepths.resize(static_cast<unsigned int>(points.size()));
    for (unsigned int i = 0; i < points.size(); ++i) {
      header.points[i][0] = points[i].get_oX();
      header.points[i][1] = points[i].get_oY();
      header.points[i][2] = points[i].get_oZ();
      header.desiredFeatures[2 * i] = desired[i].get_x();
      header.desiredFeatures[2 * i + 1] = desired[i].get_y();
      header.desiredDepths[i] = 1 / desired[i].get_Z();
    }
    header.dt = settings.dt;
    header.servo = settings; // what `visp-active replay` runs the recording through
    recorder = std::make_unique<visp_active::SequenceRecorder>(recordPath, header);
  }
  std::ofstream csv;
  if (csvPath) {
    csv.open(csvPath);
    csv << "t,tx,ty,tz,rx,ry,rz,vx,vy,vz,wx,wy,wz,nu,z_norm\n" << std::setprecision(17);
  }
  vpColVector u(6, 0.0), chi(points.size());
  double nu0 = 0;
  const unsigned int periods = 12000; // 12 s at 1 kHz
  // The loop's clock: a real loop reads vpTime::measureTimeSecond() each period; this simulated one
  // starts there and advances by dt (the servo's times are relative to its first now: the run is
  // the same whatever the clock reads).
  const double start = vpTime::measureTimeSecond();
  //! [loop]
  for (unsigned int k = 0; k <= periods; ++k) {
    const double t = k * settings.dt, now = start + t;
    const vpHomogeneousMatrix cMo = robot.getPosition().inverse();
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].track(cMo);
      vpFeatureBuilder::create(current[i], points[i]);
      chi[static_cast<unsigned int>(i)] = 1 / points[i].get_Z(); // the truth, only to report |z|
    }
    // a measurement every period, exposed now; u is the twist the camera executes (vpSimulatorCamera
    // has no getVelocity(): it executes the last command, after its saturation below)
    servo.updateAt(now, current, now, u);
    if (recorder) { // what the servo was given: the period, the twist, the frame; and the truth
      for (unsigned int i = 0; i < points.size(); ++i) {
        s[2 * i] = current[i].get_x();
        s[2 * i + 1] = current[i].get_y();
      }
      recorder->period(t, settings.dt, u);
      recorder->frame(t, s);
      recorder->pose(t, cMo);
    }
    if (servo.status() == visp_active::ServoStatus::Diverged) {
      std::cerr << "servo-camera: " << servo.message() << "\n";
      return 1;
    }
    if (k == 0)
      nu0 = servo.nu();
    if (csvPath) {
      const vpPoseVector pose(cMo);
      csv << t;
      for (unsigned int j = 0; j < 6; ++j)
        csv << ',' << pose[j];
      for (unsigned int j = 0; j < 6; ++j)
        csv << ',' << u[j];
      csv << ',' << servo.nu() << ',' << (chi - servo.chiHat()).frobeniusNorm() << '\n';
    }
    if (k == periods)
      break;
    robot.setVelocity(vpRobot::CAMERA_FRAME, u);      // moves the camera by u for dt
    u = vpRobot::saturateVelocities(servo.command(), vMax); // what vpSimulatorCamera will execute next
  }
  //! [loop]
  if (recorder)
    recorder->close(); // throws std::system_error naming the file if one could not be written
  const double nuFinal = servo.nu(), zFinal = (chi - servo.chiHat()).frobeniusNorm();
  const bool converged = nuFinal <= 1e-4 * nu0;
  std::cout << "servo-camera: nu " << nu0 << " -> " << nuFinal << " (" << nuFinal / nu0 << " nu0), |z| -> " << zFinal
            << ", law (4) left at t = " << servo.switching().switchTime() << " s, law (3) from t = "
            << servo.switching().classicalTime() << " s: " << (converged ? "converged" : "NOT converged") << "\n";
  return converged ? 0 : 1;
}
