// core-only: ActiveServo with nothing but visp_active::core and ViSP's core. The camera is
// integrated here (the exponential map of the twist), the features are the exact projections:
// exits 0 once the servo has converged (nu <= 1e-4 nu0 within 12 s), 1 otherwise.
#include <iostream>
#include <vector>

#include <visp3/core/vpExponentialMap.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include <visp_active/core/ActiveServo.h>

int main()
{
  std::vector<vpPoint> points = {vpPoint(-0.05, -0.05, 0), vpPoint(0.05, -0.05, 0), vpPoint(0.05, 0.05, 0),
                                 vpPoint(-0.05, 0.05, 0)};
  std::vector<vpFeaturePoint> desired(points.size()), current(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    points[i].track(vpHomogeneousMatrix(0, 0, 0.5, 0, 0, 0));
    vpFeatureBuilder::create(desired[i], points[i]);
  }
  const visp_active::ServoSettings settings;
  visp_active::ActiveServo servo(desired, visp_active::ControlLaw::Active, visp_active::DepthSource::Observer,
                                 settings);
  vpHomogeneousMatrix cMo(0.05, -0.03, 0.65, vpMath::rad(10), vpMath::rad(-15), vpMath::rad(30));
  vpColVector u(6, 0.0);
  double nu0 = 0;
  for (unsigned int k = 0; k <= 12000; ++k) { // 12 s at the servo's period
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].track(cMo);
      vpFeatureBuilder::create(current[i], points[i]);
    }
    servo.update(current, k * settings.dt, u);
    if (k == 0)
      nu0 = servo.nu();
    cMo = vpExponentialMap::direct(u, settings.dt).inverse() * cMo; // the camera moved by u over dt
    u = servo.command();
  }
  const bool converged = servo.nu() <= 1e-4 * nu0;
  std::cout << "core-only: nu " << servo.nu() / nu0 << " nu0 after 12 s, " << visp_active::servoStatusName(servo.status()) << "\n";
  return converged ? 0 : 1;
}
