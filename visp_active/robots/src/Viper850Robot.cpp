#include <visp_active/robots/Viper850Robot.h>

#include <cmath>
#include <stdexcept>

#include <visp3/core/vpMath.h>

namespace visp_active
{
namespace
{
/*! vpViper850 with its Denavit-Hartenberg lengths readable (they are protected in vpViper). */
struct Viper850Geometry : vpViper850 {
  double shoulder(const vpColVector &q) const // distance of the wrist centre to the axis of joint 1
  {
    return a2 * std::cos(q[1]) - a3 * std::cos(q[1] + q[2]) + std::sin(q[1] + q[2]) * d4 + a1;
  }
  // its derivatives in q2 and q3
  double shoulderDq2(const vpColVector &q) const
  {
    return -a2 * std::sin(q[1]) + a3 * std::sin(q[1] + q[2]) + std::cos(q[1] + q[2]) * d4;
  }
  double shoulderDq3(const vpColVector &q) const
  {
    return a3 * std::sin(q[1] + q[2]) + std::cos(q[1] + q[2]) * d4;
  }
  double elbow(const vpColVector &q) const { return a3 * std::sin(q[2]) + std::cos(q[2]) * d4; }
  double elbowDq3(const vpColVector &q) const { return a3 * std::cos(q[2]) - std::sin(q[2]) * d4; }
};
// the bands of the singularities' margins: |sin q5| and metres
constexpr double kWristBand = 0.15, kLengthBand = 0.1;
// vpSimulatorViper850's distances to the singularities (singularityTest): |sin q5|, and metres for the others
constexpr double kSingularityDistance = 0.1;

vpHomogeneousMatrix cameraOf(const vpViper850 &model)
{
  vpHomogeneousMatrix eMc;
  model.get_eMc(eMc);
  return eMc;
}
} // namespace

Viper850Robot::Viper850Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxJointSpeed,
                             double maxTranslationSpeed, double maxRotationSpeed)
  : ArmRobot(fMo, cameraOf(vpViper850()), vpViper850().getJointMin(), vpViper850().getJointMax(),
             vpColVector(6, maxJointSpeed), maxTranslationSpeed, maxRotationSpeed)
{
  initialise(q0);
}

vpColVector Viper850Robot::homeJoints()
{
  vpColVector q(6, 0.0);
  q[1] = vpMath::rad(-105);
  q[2] = vpMath::rad(220);
  q[4] = vpMath::rad(30);
  return q;
}

vpHomogeneousMatrix Viper850Robot::defaultTarget()
{
  // 0.80 m in front of the base, 15 cm to its side, 6 cm above it, facing the robot and tilted
  // 34 deg: the wrist centre stays off the axis of joint 1 (the shoulder singularity) for more of
  // the poses users try than in front of the base (3 of 300 start at it against 8, docs/robots.md),
  // and the default desired pose is reached near homeJoints().
  const double tilt = vpMath::rad(34), c = std::cos(tilt), s = std::sin(tilt);
  const double R[3][3] = {{0, -c, s}, {-1, 0, 0}, {0, -s, -c}}; // columns: x_o = -y_f, y_o, z_o
  vpHomogeneousMatrix fMo;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      fMo[i][j] = R[i][j];
  fMo[0][3] = 0.80;
  fMo[1][3] = 0.15;
  fMo[2][3] = 0.06;
  return fMo;
}

vpHomogeneousMatrix Viper850Robot::cameraPoseAt(const vpColVector &q)
{
  static const vpViper850 model;
  if (q.size() != 6)
    throw std::invalid_argument("the Viper 850 has 6 joints, got " + std::to_string(q.size()) + " positions");
  return model.get_fMc(q);
}

vpColVector Viper850Robot::solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                       const vpColVector &guess)
{
  const vpViper850 model;
  vpColVector q = guess;
  if (model.getInverseKinematics(fMo * cMo.inverse(), q) == 0)
    throw std::invalid_argument("the Viper 850 cannot reach this camera pose within its joint limits");
  return q;
}

void Viper850Robot::jacobian(const vpColVector &q, vpMatrix &eJe) const { m_model.get_eJe(q, eJe); }

vpHomogeneousMatrix Viper850Robot::cameraPose(const vpColVector &q) const { return m_model.get_fMc(q); }

unsigned int Viper850Robot::singularities(const vpColVector &q, Singularity *out) const
{
  static const Viper850Geometry geometry;
  const double s5 = std::sin(q[4]), elbow = geometry.elbow(q), shoulder = geometry.shoulder(q);
  const double elbowSign = elbow >= 0 ? 1 : -1, shoulderSign = shoulder >= 0 ? 1 : -1;
  out[0] = {"wrist singularity (joint 5 near 0 deg)", std::abs(s5) - kSingularityDistance, kWristBand,
            {0, 0, 0, 0, (s5 >= 0 ? 1 : -1) * std::cos(q[4]), 0}};
  out[1] = {"elbow singularity (joint 3, arm stretched)", std::abs(elbow) - kSingularityDistance, kLengthBand,
            {0, 0, elbowSign * geometry.elbowDq3(q), 0, 0, 0}};
  out[2] = {"shoulder singularity (wrist centre on the axis of joint 1)", std::abs(shoulder) - kSingularityDistance,
            kLengthBand, {0, shoulderSign * geometry.shoulderDq2(q), shoulderSign * geometry.shoulderDq3(q), 0, 0, 0}};
  return 3;
}
} // namespace visp_active
