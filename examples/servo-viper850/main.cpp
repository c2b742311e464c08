// servo-viper850: the Viper 850 arm of ViSP's model with the camera eye-in-hand
// (visp_active::Viper850Robot), four vpFeaturePoint, visp_active::ActiveServo (the paper's case 1).
//
// The arm takes the camera twist through its Jacobian, saturates its joint speeds and stops at a
// joint limit; the servo is told the arm's limits (MotionLimits: it bounds its command, the
// null-space part first, and keeps away from the limits) and the twist the arm actually executed.
// Prints its figures; exit status 0 when it converged (nu_final <= 1e-4 nu0), 1 otherwise.
#include <iostream>
#include <vector>

#include <visp3/core/vpMath.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/robots/Robot.h>
#include <visp_active/robots/Viper850Robot.h>

namespace
{
/*! The true inverse depths of the points at cMo, only to report the estimate's error. */
vpColVector chiTrue(std::vector<vpPoint> points, const vpHomogeneousMatrix &cMo)
{
  vpColVector chi(static_cast<unsigned int>(points.size()));
  for (unsigned int i = 0; i < chi.size(); ++i) {
    points[i].track(cMo);
    chi[i] = 1 / points[i].get_Z();
  }
  return chi;
}
} // namespace

int main()
{
  std::vector<vpPoint> points = {vpPoint(-0.05, -0.05, 0), vpPoint(0.05, -0.05, 0), vpPoint(0.05, 0.05, 0),
                                 vpPoint(-0.05, 0.05, 0)};
  const vpHomogeneousMatrix cdMo(0, 0, 0.5, 0, 0, 0);
  const vpHomogeneousMatrix cMo0(0.05, -0.03, 0.65, vpMath::rad(10), vpMath::rad(-15), vpMath::rad(30));
  std::vector<vpFeaturePoint> desired(points.size()), current(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    points[i].track(cdMo);
    vpFeatureBuilder::create(desired[i], points[i]);
  }

  // The arm, its joints solved for cMo0 with the target where visp-active puts it by default.
  const visp_active::RobotSettings arm;
  const vpHomogeneousMatrix fMo = visp_active::Viper850Robot::defaultTarget();
  visp_active::Viper850Robot robot(
      visp_active::Viper850Robot::solveJoints(fMo, cMo0, visp_active::Viper850Robot::homeJoints()), fMo,
      arm.maxJointSpeed);

  // The bounded excitation (the default, said here for the reader): the orbit that excites the
  // observer, planned within the joint speeds, joint limits and singularities the arm reports.
  visp_active::ServoSettings settings;
  settings.excitation = visp_active::ExcitationMode::Bounded;
  visp_active::ActiveServo servo(desired, visp_active::ControlLaw::Active, visp_active::DepthSource::Observer,
                                 settings);
  double nu0 = 0, margin = 1e9;
  const unsigned int periods = 12000;
  visp_active::MotionLimits limits;
  for (unsigned int k = 0; k <= periods && !robot.stopped(); ++k) {
    const vpHomogeneousMatrix cMo = robot.cMo();
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].track(cMo);
      vpFeatureBuilder::create(current[i], points[i]);
    }
    robot.motionLimits(limits); // joint speeds, joint limits and singularities at this configuration
    servo.setMotionLimits(limits);
    servo.update(current, k * settings.dt, robot.velocity()); // the twist the arm executes
    if (k == 0)
      nu0 = servo.nu();
    margin = std::min(margin, vpMath::deg(robot.jointMargins().getMinValue()));
    robot.move(settings.dt);
    robot.setVelocity(servo.command());
  }
  // converged, and the excitation was planned within the arm's bounds (its periods projected)
  const bool converged = !robot.stopped() && servo.nu() <= 1e-4 * nu0 && servo.boundedPeriods() > 0;
  std::cout << "servo-viper850: nu " << nu0 << " -> " << servo.nu() << " (" << servo.nu() / nu0
            << " nu0), |z| -> " << (chiTrue(points, robot.cMo()) - servo.chiHat()).frobeniusNorm()
            << ", bounded excitation over " << servo.boundedPeriods() << " periods (" << servo.excitationFallbacks()
            << " fell back), smallest joint margin " << margin << " deg, robot " << robot.status()
            << (robot.stopped() ? " (" + robot.message() + ")" : "") << ": "
            << (converged ? "converged" : "NOT converged") << "\n";
  return converged ? 0 : 1;
}
