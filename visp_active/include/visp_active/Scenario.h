/*!
  \file Scenario.h
  \brief Parameters of one servoing experiment; the defaults are the paper's (Sect. IV, data/paper.toml).
*/
#pragma once

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/ActivationCriterion.h>

namespace visp_active
{
/*!
  \struct Scenario
  \brief Target, poses, gains and integration settings. Default-constructed, it is the paper's
  scenario: a 0.10 m square of four points, cdMo = (0, 0, 0.5) m, cMo(0) = (0.05, -0.03, 0.65) m
  with theta-u (10, -15, 30) deg, chi_hat(0) = 1 m^-1, k_p = k_v = 4, alpha = 500, d = 1, k = 1,
  gamma = 1, k_sigma = 10, k_d = 4, nu_s = 0.05, dt = 1 ms for 12 s.

  The comment after each member names its key in the TOML configuration ("section.key").
*/
struct Scenario {
  vpMatrix points;                 //!< target.points: N x 3 object-frame coordinates (m), N >= 3
  vpHomogeneousMatrix cdMo;        //!< poses.desired
  vpHomogeneousMatrix cMo;         //!< poses.initial
  double chiHat0 = 1.0;            //!< observer.chi_hat0: initial inverse depth of every point (1/m)
  double alpha = 500;              //!< observer.alpha
  double d = 1;                    //!< observer.d
  double kp = 4;                   //!< control.kp
  double kv = 4;                   //!< control.kv
  double k = 1;                    //!< active.k: gradient step of r = k grad V
  double gamma = 1;                //!< active.gamma
  double kSigma = 10;              //!< active.k_sigma
  double kd = 4;                   //!< active.k_d: damping of the whole twist
  ActivationCriterion::Mode activation = ActivationCriterion::Mode::Excitation; //!< active.activation
  double activationThreshold = 0.01; //!< active.threshold
  double nuSwitch = 0.05;          //!< switching.nu_switch
  double alignRatio = 0.05;        //!< switching.align_ratio
  double nuFloor = 0.01;           //!< switching.nu_floor
  double kAlign = 10;              //!< switching.k_align
  /*!
    switching.align_when_inactive: in the norm phase, once the active term is off, spend the null
    space on the alignment task instead of the bare damping r = -k k_d u. Law (4) controls nu only;
    with the null space idle its other error directions evolve freely and can swirl (e' large and
    orthogonal to e), which J_nu' feeds back through its |e_perp|^2 / nu term: at some poses the
    camera diverges (tests/cpp/test_case_simulation.cpp). false gives the bare damping.
  */
  bool alignWhenInactive = true;
  double lostTimeout = 0.2;        //!< tracking.lost_timeout: run on predictions this long without a measurement (s)
  double brakeRate = 10;           //!< tracking.brake_rate: then u' = -brake_rate u until at rest (1/s)
  double dt = 1e-3;                //!< simulation.dt (s)
  double duration = 12;            //!< simulation.duration (s)

  /*! The paper's scenario. */
  Scenario();

  /*! Pose from translation (m) and theta-u rotation (degrees), ViSP's (tx, ty, tz, tux, tuy, tuz) order. */
  static vpHomogeneousMatrix poseFromDegrees(double tx, double ty, double tz, double rx, double ry, double rz);

  /*! Inverse of poseFromDegrees: (tx, ty, tz, rx, ry, rz), metres and theta-u degrees (vpPoseVector). */
  static vpColVector poseToDegrees(const vpHomogeneousMatrix &M);

  /*! The corners (-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0) of a square of side \p size (4 x 3): the
      paper's target for size 0.10 m, and the tag's black square in image mode. */
  static vpMatrix squareCorners(double size);

  /*! Number of points N. */
  unsigned int pointCount() const { return points.getRows(); }

  /*!
    Exact projection of the target at pose cMo: s (2N, normalized) and chi = 1/Z (N).
    \return the index of the first point with Z <= 0 (s and chi then incomplete), or -1.
  */
  int project(const vpHomogeneousMatrix &cMo, vpColVector &s, vpColVector &chi) const;

  /*! Throws std::invalid_argument naming the offending key when a parameter is out of range,
      when N < 3, or when a point is behind the camera at the initial or desired pose. */
  void validate() const;
};
} // namespace visp_active
