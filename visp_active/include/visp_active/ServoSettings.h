/*!
  \file ServoSettings.h
  \brief Gains and switches of ActiveServo: the paper gives the laws, the defaults are ours.
*/
#pragma once

#include <visp_active/ActivationCriterion.h>

namespace visp_active
{
/*!
  \struct ServoSettings
  \brief Everything ActiveServo needs besides the desired features: the gains of laws (3) and (4),
  of the observer (2) and of the active cost, the activation and switching settings, the behaviour
  without measurements, and the control period.

  The paper (Spica, Robuffo Giordano, Chaumette, Sect. IV) gives the laws, the cost and the four
  cases but no numbers: every default here is this project's choice, tuned on the default
  scenario (data/paper.toml). The comment after each member names its TOML key ("section.key").
*/
struct ServoSettings {
  double kp = 4;                   //!< control.kp: proportional gain of laws (3) and (4)
  double kv = 4;                   //!< control.kv: derivative gain of laws (3) and (4)
  double alpha = 500;              //!< observer.alpha: estimation gain of eq. (2)
  double d = 1;                    //!< observer.d: observer gain of the image direction the motion does not excite
  double chiHat0 = 1.0;            //!< observer.chi_hat0: initial inverse depth of every point (1/m)
  double k = 1;                    //!< active.k: gradient step of r = k grad V
  double gamma = 1;                //!< active.gamma: saturation of the log reward of V
  double kSigma = 10;              //!< active.k_sigma: weight of the excitation reward of V
  double kd = 4;                   //!< active.k_d: damping of the whole twist in V
  ActivationCriterion::Mode activation = ActivationCriterion::Mode::Excitation; //!< active.activation
  double activationThreshold = 0.01; //!< active.threshold
  double nuSwitch = 0.05;          //!< switching.nu_switch: law (4) is left below this nu
  double alignRatio = 0.05;        //!< switching.align_ratio: rho of the alignment test
  double nuFloor = 0.01;           //!< switching.nu_floor: law (3) takes over below this nu, aligned or not
  double kAlign = 10;              //!< switching.k_align: rate (1/s) of the alignment phase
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
  double dt = 1e-3;                //!< simulation.dt: the control period (s)

  /*! Throws std::invalid_argument naming the TOML key of the first value out of range. */
  void validate() const;
};
} // namespace visp_active
