/*!
  \file ServoSettings.h
  \brief Gains and switches of ActiveServo: the paper gives the laws, the defaults are ours.
*/
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <visp_active/core/ActivationCriterion.h>
#include <visp_active/core/CameraSettings.h>

namespace visp_active
{
/*! How the active term spends the null space of the main task (active.excitation). */
enum class ExcitationMode {
  /*! The paper's: r = k grad V, the gradient of the cost of ActiveCost (mean sigma^2, log reward),
      the command then bounded (the null-space part scaled first). */
  Gradient,
  /*! Ours: the orbit of OrbitExcitation (the weakest point's excitation, along a direction that
      turns slowly) at active.orbit_speed, and the command projected within the robot's bounds, the
      features' image bounds and the main task (TwistProjection, one small QP a period). */
  Bounded
};

/*! "gradient" or "bounded". */
std::string excitationModeName(ExcitationMode mode);
/*! Inverse of excitationModeName; throws std::invalid_argument listing the valid names. */
ExcitationMode excitationModeFromName(const std::string &name);

/*! A setting's value as data/paper.toml writes it: a number, a flag or a mode's name. */
struct SettingValue {
  /*! Which of the three a value is. */
  enum class Kind {
    Number, //!< a number: a gain, a time, a speed
    Flag,   //!< true or false
    Name    //!< a mode's name
  };
  Kind kind = Kind::Number; //!< which of the three this value is
  double number = 0; //!< Kind::Number
  bool flag = false; //!< Kind::Flag
  std::string name;  //!< Kind::Name: "bounded", "excitation", ...

  /*! The same kind and the same value (all three members, as keyValues() fills them). */
  bool operator==(const SettingValue &other) const
  {
    return kind == other.kind && number == other.number && flag == other.flag && name == other.name;
  }
};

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
  double k = 1;                    //!< active.k: gradient step of r = k grad V (gradient excitation; both: a limit's push)
  double gamma = 1;                //!< active.gamma: saturation of the log reward of V (gradient excitation)
  double kSigma = 10;              //!< active.k_sigma: weight of the excitation reward of V (gradient excitation)
  double kD = 4;                   //!< active.k_d: damping of the whole twist in V (gradient; both: a limit's push)
  /*! active.k_e: weight of the swirl penalty -(k_e / 2) |e_perp|^2 / nu^2 added to V while the
      optimisation is on (ActiveCost::addSwirlPenalty): the ascent excites without turning e, so
      that the observer can follow the excitation's direction. 0: none. The gradient excitation's. */
  double kE = 0.005;
  /*!
    active.seed (m/s): where the gradient ascent of V is stuck on its symmetric equilibrium (a pure
    rotation about the optical axis, an approach along it: the lateral gradient
    -(2 v_z / N) sum_i (x_i, y_i) vanishes, ActiveCost::ascentRatio() < 0.3), the optimisation brings
    the speed along ActiveCost::seedDirection() up to this, at 40/s, then lets the ascent carry on.
    0.1 m/s is a tenth of the speeds the ascent reaches elsewhere; 0 disables it. The gradient
    excitation's.
  */
  double seed = 0.1;
  /*! active.orbit_speed (m/s): the lateral speed of the bounded excitation's orbit about the
      target (OrbitExcitation), as far as the bounds let it; and with either excitation, below
      switching.nu_switch while the estimate is poor (a target that moved), where law (3) regulates
      the dominant directions of L and the camera orbits along the weakest (SecondOrderIbvs, the
      freed directions). */
  double orbitSpeed = 0.7;
  ExcitationMode excitation = ExcitationMode::Bounded; //!< active.excitation (docs/loops.md compares the two)
  /*! active.turn_rate (rad/s): the fastest the bounded excitation's direction turns in the camera
      frame (OrbitExcitation): the observer follows an excitation whose direction holds still. */
  double turnRate = 1;
  /*! active.fov_margin (pixels): the bounded excitation keeps the features this far inside the
      image of camera.*, none of them nearing its border faster than active.limit_rate times its
      distance to it. */
  double fovMargin = 20;
  CameraSettings camera;           //!< camera.*: the image the features must stay in
  ActivationCriterion::Mode activation = ActivationCriterion::Mode::Excitation; //!< active.activation
  double thresholdOn = 0.1;        //!< active.threshold_on: on again when the estimated depth error exceeds this (ActivationCriterion)
  double thresholdOff = 0.01;      //!< active.threshold_off: off when the predicted fraction left falls below this
  double nuSwitch = 0.05;          //!< switching.nu_switch: law (4) is left below this nu
  double alignRatio = 0.05;        //!< switching.align_ratio: rho of the alignment test
  double nuFloor = 0.01;           //!< switching.nu_floor: law (3) takes over below this nu, aligned or not
  double kAlign = 10;              //!< switching.k_align: rate (1/s) of the alignment phase
  /*!
    switching.swirl_limit (rad/s): in the norm phase the optimisation moves e about s* (e' orthogonal
    to e), turning it at w = |e_perp| / nu. Under explicit Euler a rotation at w grows by about
    (w dt)^2 / 2 a step; the law damps the twist by k k_d dt a step, so past about
    sqrt(2 k k_d / dt) = 89 rad/s the swirl grows without bound, faster as nu shrinks, and the
    camera diverges: where e nears the left null space of L, |J_nu| dips and the kick of J_nu^+
    starts it. Above the limit the alignment law takes over, fully at twice it. 20 rad/s keeps
    the Euler growth at 2e-4 a step, a twentieth of the damping; 0 disables it.
  */
  double swirlLimit = 20;
  /*!
    switching.align_when_inactive: true starts the alignment phase as soon as the optimisation is
    off (and nu decreases); false, the default, is the paper's structure: the norm law goes on with
    its idle null space damped (r = -k k_d u) until nu < nu_switch, then the alignment phase. With
    the swirl limiter both are stable; docs/method.md compares them over the claims' poses, with
    the command that measures it.
  */
  bool alignWhenInactive = false;
  double lostTimeout = 0.2;        //!< tracking.lost_timeout: run on predictions this long without a measurement (s)
  /*! tracking.startup_timeout (s): before the first measurement the servo brakes (ServoStatus::Braking)
      and waits for it this long at most, then declares the target lost; 0, the default: it waits
      however long the camera takes (a camera warming up, a tracker initialising). */
  double startupTimeout = 0;
  double brakeRate = 10;           //!< tracking.brake_rate: then u' = -brake_rate u until at rest (1/s)
  /*! tracking.max_latency (s): how late a measurement may come (its stamp before now); the servo
      keeps this much history of its states and of the twists to use it at its stamp. 0: none. */
  double maxLatency = 0.1;
  double dt = 1e-3;                //!< simulation.dt: the nominal control period (s)
  /*! control.max_translation_speed (m/s): the command's |v| is bounded to this, the part in the null
      space of the main task giving way first; 0: no bound. */
  double maxTranslationSpeed = 0;
  double maxRotationSpeed = 0;     //!< control.max_rotation_speed (rad/s): the same for |w|; 0: no bound
  /*! active.limit_rate (1/s): below a band of MotionLimits the null-space motion recovers the
      margin at this rate, and the command never lets a margin fall faster than this rate times it. */
  double limitRate = 2;
  double divergenceSpeed = 10;         //!< limits.max_speed: a command |v| beyond this (m/s) has left physics: ServoStatus::Diverged
  double divergenceRotationSpeed = 20; //!< limits.max_rotation_speed: the same for |w| (rad/s)
  double maxInverseDepth = 1e3;        //!< limits.max_inverse_depth: chi_hat must stay in (0, this] (1/m: a depth of 1 mm)

  /*! Throws std::invalid_argument naming the TOML key of the first value out of range. */
  void validate() const;

  /*! The keys of data/paper.toml the servo's behaviour depends on, but for its image (camera.*) and
      its period (simulation.dt), which a recording's header holds: each with its value, in the
      file's order ("observer.alpha", 500, ...). What a recording carries ([servo]) so that a replay
      runs the servo that ran. */
  std::vector<std::pair<std::string, SettingValue>> keyValues() const;
  /*! Sets the setting of \p key (one of keyValues()'s) to \p value. Throws std::invalid_argument
      naming the key for another key, a value of another kind or an unknown mode name; the range is
      validate()'s to check. */
  void setKey(const std::string &key, const SettingValue &value);
};
} // namespace visp_active
