/*!
  \file CaseMetrics.h
  \brief The figures of one run (metrics.json), accumulated sample by sample.
*/
#pragma once

#include <vector>
#include <utility>

#include <visp3/core/vpColVector.h>

namespace visp_active
{
/*!
  \struct CaseMetrics
  \brief The figures of one case, accumulated at each control step so that they exist whether or
  not the time series are kept. NaN stands for "never" or "not available".

  nu is the error norm of the last measured features (NaN before the first measurement), z the
  norm of chi - chi_hat.
*/
struct CaseMetrics {
  double nu0;              //!< nu at the first measurement
  double nuFinal;          //!< nu at the last measurement
  double nuTrueFinal;      //!< error norm of the exact projection at the end
  double tNu1pct;          //!< first time nu < 1 % of nu0
  /*! First time nu < max(1 % of nu0, kFloorBand nuFloor): tNu1pct where the sensor's floor lies
      below 1 % of nu0, else the time nu reaches the floor's band (the servo's time, not the sensor's). */
  double tNuReached;
  double z0;               //!< z at the first step
  double zFinal;           //!< z at the end
  double tZ10pct;          //!< first time z < 10 % of z0 (0 when z0 = 0)
  double tZ20pct;          //!< first time z < 20 % of z0 (0 when z0 = 0)
  double z3s;              //!< z at the first step at or after 3 s
  double tActiveEnd;       //!< last time the active term was on
  double vMax = 0;         //!< largest |v| (m/s)
  double wMax = 0;         //!< largest |w| (rad/s)
  double tEnd;             //!< time of the last step
  double nuDecayRate;      //!< -d ln(nu) / dt over the last decayWindow seconds (1/s)
  bool earlyStop = false;  //!< true when the run stopped once converged (the final values are at the stop)
  bool converged = false;  //!< completed with nu_final <= Scenario::convergedTolerance nu0
  /*! Once the norm phase (law (4)) has ended, nu never rose from one step to the next (false while
      it has not ended, or after a step without a measured nu): the monotone decrease the switching
      of the paper keeps, over every step, not only the recorded ones. */
  bool nuMonotoneAfterNorm = false;
  /*! Once the norm phase has ended, the largest rise of nu above the lowest nu reached since (0:
      monotone; NaN while the norm phase lasts, or for good after a step without a measured nu).
      With measured features nu carries the sensor's error: its rise is compared with nuFloor. */
  double nuRiseAfterNorm;
  /*! The sensor's floor on nu near the goal (FeatureSensor::errorFloor; 0 for exact features, NaN
      when the sensor cannot tell), set by CaseSimulation. */
  double nuFloor;
  unsigned int samples = 0; //!< control steps added
  /*! Periods whose command the bounded excitation projected within the bounds
      (ActiveServo::boundedPeriods, ExcitationMode::Bounded). */
  unsigned int boundedPeriods = 0;
  /*! Periods of the bounded excitation that fell back on the gradient law under the bounds
      (ActiveServo::excitationFallbacks): the main task alone broke a bound, or the projection failed. */
  unsigned int excitationFallbacks = 0;

  static constexpr double kDecayWindow = 4; //!< seconds of nuDecayRate
  /*! nu within this many nuFloor is at the floor (the early stop of a measured run, the claims of
      visp_active.sweep): the norm of 8 Gaussian coordinates exceeds 3 times its RMS with
      probability 3e-12 (chi-square of 8 degrees beyond 72), so a frame's error alone stays within it. */
  static constexpr double kFloorBand = 3;

  CaseMetrics();
  /*! Adds the sample of one control step; \p normPhase: the servo was in the norm phase (law (4)). */
  void add(double t, double nu, double nuTrue, double z, bool active, const vpColVector &u, bool normPhase = false);
  /*! Sizes the buffer of the last kDecayWindow seconds for steps of dt, so that add() never allocates. */
  void reserve(double dt);
  /*! Computes the figures that need the whole run (nuDecayRate). */
  void finish();

private:
  double m_firstMeasured;
  // (t, nu) of the last decayWindow seconds: m_recent[m_head...], compacted in place when full, so
  // that the buffer stops growing once it holds twice the window (no allocation in a run's steady state)
  std::vector<std::pair<double, double>> m_recent;
  size_t m_head = 0;
  bool m_normEnded = false; // a step outside the norm phase was added: nu is followed from there on
  double m_previousNu = 0;
  double m_lowestNu = 0; // since the norm phase ended
};
} // namespace visp_active
