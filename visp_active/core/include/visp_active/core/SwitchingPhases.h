/*!
  \file SwitchingPhases.h
  \brief The phases of case 1: norm law (4), alignment, classical law (3).
*/
#pragma once

#include <string>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

#include <visp_active/core/ServoSettings.h>

namespace visp_active
{
/*! Control phase; the integer values are what logs and CSV files store. */
enum class Phase { Norm = 0, Align = 1, Classical = 2 };

/*! "norm", "align" or "classical". */
std::string phaseName(Phase phase);

/*!
  \class SwitchingPhases
  \brief The phases of case 1: the norm law (4) while the optimisation is on, the alignment phase,
  the classical law (3), and back to (4) when the optimisation turns on again.

  - Norm -> Align when the active term turns off (with alignWhenInactive; otherwise the norm law
    goes on with its idle null space damped), or when \f$ \nu < \nu_s \f$ (ServoSettings::nuSwitch): law (4) is
    never used near nu = 0, where \f$ \dot{\mathbf{J}}_\nu \f$ grows like \f$ 1/\nu \f$.
  - Align -> Classical when
    \f$ \|\mathbf{e}_\perp\| \le (\rho + \beta)\,\|\dot{\mathbf{e}}\| \f$ (rho: ServoSettings::alignRatio), with
    \f$ \beta = \|(\mathbf{I} - \mathbf{L}\mathbf{L}^\dagger)\mathbf{e}\| / \nu \f$ the sine of the angle between e and
    the range of L. Since \f$ \dot{\mathbf{e}} = \mathbf{L}\mathbf{u} \f$ lies in that range,
    \f$ \|\mathbf{e}_\perp\|/\|\dot{\mathbf{e}}\| \ge \beta \f$ whatever u: with 2N > 6 features e is in general not
    in the range of L and the plain test \f$ \|\mathbf{e}_\perp\| \le \rho\|\dot{\mathbf{e}}\| \f$ could never hold
    (beta is about 0.1 to 0.2 in the default scenario); where e is in the range, beta = 0 and it
    is that plain test. As a safeguard against the singularity, Classical is also entered when
    nu falls below \f$ \nu_f \f$ (ServoSettings::nuFloor) before alignment (alignmentForced()).
  - Align or Classical -> Norm when the active term turns on again (ActivationCriterion) while
    \f$ \nu \ge \nu_s \f$: the optimisation needs the null space of (4).
*/
class SwitchingPhases
{
public:
  /*! \param nuSwitch nu_s, \param alignRatio rho in (0, 1), \param nuFloor nu_f in (0, nu_s),
      \param alignWhenInactive leave the norm law as soon as the active term is off. */
  SwitchingPhases(double nuSwitch, double alignRatio, double nuFloor, bool alignWhenInactive);
  /*! The thresholds of \p settings (switching.*): nuSwitch, alignRatio, nuFloor, alignWhenInactive. */
  explicit SwitchingPhases(const ServoSettings &settings);

  /*! Applies the transitions at time t for error e, its rate eDot, the interaction matrix L and
      the activation decision; returns the phase to use now. */
  Phase update(double t, const vpColVector &e, const vpColVector &eDot, const vpMatrix &L, bool active = false);

  /*! \f$ \beta = \|(\mathbf{I} - \mathbf{L}\mathbf{L}^\dagger)\mathbf{e}\| / \|\mathbf{e}\| \f$: the smallest
      \f$ \|\mathbf{e}_\perp\|/\|\dot{\mathbf{e}}\| \f$ any twist can reach. */
  static double unreachableFraction(const vpColVector &e, const vpMatrix &L);

  /*! The phase the last update() returned (Phase::Norm before the first). */
  Phase phase() const { return m_phase; }
  /*! Time law (4) was first left (NaN while in Norm). */
  double switchTime() const { return m_switchTime; }
  /*! Time the classical law (3) first took over (NaN before). */
  double classicalTime() const { return m_classicalTime; }
  /*! True when Classical was ever entered by the nu_f safeguard rather than by alignment. */
  bool alignmentForced() const { return m_forced; }
  /*! Times the norm law was entered again after being left. */
  unsigned int reentries() const { return m_reentries; }

  /*! \f$ \nu_s \f$: law (4) is left below this nu (ServoSettings::nuSwitch). */
  double nuSwitch() const { return m_nuSwitch; }
  /*! \f$ \rho \f$ of the alignment test \f$ \|\mathbf{e}_\perp\| \le (\rho + \beta)\,\|\dot{\mathbf{e}}\| \f$
      (ServoSettings::alignRatio). */
  double alignRatio() const { return m_alignRatio; }
  /*! \f$ \nu_f \f$: Classical is entered below this nu, aligned or not (ServoSettings::nuFloor). */
  double nuFloor() const { return m_nuFloor; }
  /*! True when the norm law is left as soon as the active term is off (ServoSettings::alignWhenInactive). */
  bool alignWhenInactive() const { return m_alignWhenInactive; }

private:
  double m_nuSwitch, m_alignRatio, m_nuFloor;
  bool m_alignWhenInactive;
  Phase m_phase = Phase::Norm;
  double m_switchTime, m_classicalTime;
  bool m_forced = false;
  unsigned int m_reentries = 0;
};
} // namespace visp_active
