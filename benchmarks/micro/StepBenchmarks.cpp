#include "StepBenchmarks.h"

#include <chrono>
#include <cmath>

#include <visp3/core/vpPoint.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/simulation/CaseSimulation.h>

namespace visp_active
{
namespace bench
{
namespace
{
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
} // namespace

std::vector<double> activeStepSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats)
{
  std::vector<double> out;
  for (unsigned int r = 0; r < repeats; ++r) {
    CaseSimulation sim(scenario, Case::Active);
    unsigned int done = 0;
    const auto t0 = Clock::now();
    while (done < steps && sim.step())
      ++done;
    out.push_back(since(t0) / done);
  }
  return out;
}

std::vector<double> vispIbvsStepSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats)
{
  std::vector<double> out;
  const unsigned int n = scenario.pointCount();
  for (unsigned int r = 0; r < repeats; ++r) {
    std::vector<vpPoint> points(n);
    std::vector<vpFeaturePoint> s(n), sd(n);
    vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT);
    task.setLambda(0.5);
    for (unsigned int i = 0; i < n; ++i) {
      points[i].setWorldCoordinates(scenario.points[i][0], scenario.points[i][1], scenario.points[i][2]);
      points[i].track(scenario.cdMo);
      vpFeatureBuilder::create(sd[i], points[i]);
      points[i].track(scenario.cMo);
      vpFeatureBuilder::create(s[i], points[i]);
      task.addFeature(s[i], sd[i]);
    }
    vpSimulatorCamera robot;
    robot.setSamplingTime(scenario.dt);
    const vpHomogeneousMatrix wMo; // the object frame is the world frame
    robot.setPosition(wMo * scenario.cMo.inverse());
    vpHomogeneousMatrix wMc;
    const auto t0 = Clock::now();
    for (unsigned int k = 0; k < steps; ++k) {
      robot.getPosition(wMc);
      const vpHomogeneousMatrix cMo = wMc.inverse() * wMo;
      for (unsigned int i = 0; i < n; ++i) {
        points[i].track(cMo);
        vpFeatureBuilder::create(s[i], points[i]);
      }
      robot.setVelocity(vpRobot::CAMERA_FRAME, task.computeControlLaw());
    }
    out.push_back(since(t0) / steps);
  }
  return out;
}

std::vector<double> boundedPeriodSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats)
{
  std::vector<double> out;
  vpColVector sStar, chiStar, s, chi;
  scenario.project(scenario.cdMo, sStar, chiStar);
  for (unsigned int r = 0; r < repeats; ++r) {
    ActiveServo servo(sStar, chiStar, ControlLaw::Active, DepthSource::Observer, scenario);
    const std::shared_ptr<Robot> robot = makeRobot(scenario.robot, scenario.cMo);
    MotionLimits limits;
    double seconds = 0;
    unsigned int bounded = 0;
    for (unsigned int k = 0; k < steps && !robot->stopped(); ++k) {
      scenario.project(robot->cMo(), s, chi);
      if (robot->motionLimits(limits))
        servo.setMotionLimits(limits);
      const unsigned int before = servo.boundedPeriods();
      const auto t0 = Clock::now();
      servo.update(s, k * scenario.dt, robot->velocity());
      const double spent = since(t0);
      if (servo.boundedPeriods() > before) {
        seconds += spent;
        ++bounded;
      }
      robot->move(scenario.dt);
      robot->setVelocity(servo.command());
    }
    out.push_back(bounded ? seconds / bounded : NAN);
  }
  return out;
}

Scenario gridScenario(unsigned int n)
{
  Scenario sc;
  const unsigned int side = static_cast<unsigned int>(std::ceil(std::sqrt(static_cast<double>(n))));
  sc.points.resize(n, 3);
  for (unsigned int i = 0; i < n; ++i) {
    const double a = side > 1 ? static_cast<double>(i % side) / (side - 1) : 0.5;
    const double b = side > 1 ? static_cast<double>(i / side) / (side - 1) : 0.5;
    sc.points[i][0] = -0.05 + 0.10 * a;
    sc.points[i][1] = -0.05 + 0.10 * b;
    sc.points[i][2] = 0;
  }
  return sc;
}
} // namespace bench
} // namespace visp_active
