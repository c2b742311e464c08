// Timing kernels of `visp-active bench`, in C++ so that our step and ViSP's are timed alike.
#pragma once

#include <vector>

#include <visp_active/simulation/Scenario.h>

namespace visp_active
{
namespace bench
{
/*! Seconds per step of case 1 (observer, norm law (4), active term, motion, logging), one value per
    repeat, each the mean over the first \p steps steps of the scenario (the active phase). */
std::vector<double> activeStepSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats);

/*! Seconds per step of ViSP's own first-order point IBVS on the same scenario: vpServo
    (eye-in-hand, current interaction matrix) with vpFeaturePoint, moved by vpSimulatorCamera. */
std::vector<double> vispIbvsStepSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats);

/*! Seconds of ActiveServo::update alone per bounded period (ExcitationMode::Bounded: the orbit,
    the bounds of the arm and the projection), one value per repeat: case 1 of \p scenario (an
    arm's) over its first \p steps steps, the periods whose command was projected counted. */
std::vector<double> boundedPeriodSeconds(const Scenario &scenario, unsigned int steps, unsigned int repeats);

/*! The paper's scenario with N points on a regular grid filling the 0.10 m square. */
Scenario gridScenario(unsigned int n);
} // namespace bench
} // namespace visp_active
