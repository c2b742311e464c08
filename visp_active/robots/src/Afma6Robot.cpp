#include <visp_active/robots/Afma6Robot.h>

#include <cmath>
#include <stdexcept>

#include <visp3/core/vpMath.h>

namespace visp_active
{
namespace
{
// vpSimulatorAfma6's distance to its singularity (singularityTest): |q5 - 90 deg| in rad; the band
constexpr double kSingularityDistance = 0.1, kWristBand = 0.15;
constexpr double kHalfPi = 1.57079632679489661923;

vpColVector speedLimits(double prismatic, double revolute)
{
  vpColVector limits(6, revolute);
  for (unsigned int j = 0; j < 3; ++j)
    limits[j] = prismatic;
  return limits;
}
} // namespace

Afma6Robot::Afma6Robot(const vpColVector &q0, const vpHomogeneousMatrix &fMo, double maxPrismaticSpeed,
                       double maxJointSpeed, double maxTranslationSpeed, double maxRotationSpeed)
  : ArmRobot(fMo, vpAfma6().get_eMc(), vpAfma6().getJointMin(), vpAfma6().getJointMax(),
             speedLimits(maxPrismaticSpeed, maxJointSpeed), maxTranslationSpeed, maxRotationSpeed)
{
  initialise(q0);
}

vpColVector Afma6Robot::homeJoints()
{
  vpColVector q(6, 0.0);
  q[4] = vpMath::rad(45);
  return q;
}

vpHomogeneousMatrix Afma6Robot::defaultTarget()
{
  vpHomogeneousMatrix cMo; // the default desired pose, poses.desired: 0.5 m along the optical axis
  cMo[2][3] = 0.5;
  return cameraPoseAt(homeJoints()) * cMo;
}

vpHomogeneousMatrix Afma6Robot::cameraPoseAt(const vpColVector &q)
{
  static const vpAfma6 model;
  if (q.size() != 6)
    throw std::invalid_argument("the Afma6 has 6 joints, got " + std::to_string(q.size()) + " positions");
  return model.get_fMc(q);
}

vpColVector Afma6Robot::solveJoints(const vpHomogeneousMatrix &fMo, const vpHomogeneousMatrix &cMo,
                                    const vpColVector &guess)
{
  const vpAfma6 model;
  vpColVector q = guess;
  if (model.getInverseKinematics(fMo * cMo.inverse(), q, true) == 0)
    throw std::invalid_argument("the Afma6 cannot reach this camera pose within its joint limits");
  return q;
}

void Afma6Robot::jacobian(const vpColVector &q, vpMatrix &eJe) const { m_model.get_eJe(q, eJe); }

vpHomogeneousMatrix Afma6Robot::cameraPose(const vpColVector &q) const { return m_model.get_fMc(q); }

unsigned int Afma6Robot::singularities(const vpColVector &q, Singularity *out) const
{
  const double off = q[4] - kHalfPi;
  out[0] = {"wrist singularity (joint 5 near 90 deg)", std::abs(off) - kSingularityDistance, kWristBand,
            {0, 0, 0, 0, off >= 0 ? 1.0 : -1.0, 0}};
  return 1;
}
} // namespace visp_active
