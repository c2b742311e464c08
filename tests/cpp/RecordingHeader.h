// The header of a recording of a Scenario's run, and the example recording, for the tests of recordings.
#pragma once

#include <string>

#include <visp_active/recording/Sequence.h>
#include <visp_active/simulation/Scenario.h>

namespace visp_active_test
{
/*! examples/replay-log: a complete image recording (make_log.py). */
inline const std::string kExampleLog = std::string(VISP_ACTIVE_DATA_DIR) + "/../examples/replay-log";

/*! The header of a run of \p sc whose sensor takes \p rate frames per second (0: every period),
    with the servo's settings when \p settings. */
inline visp_active::Sequence headerOf(const visp_active::Scenario &sc, double rate, bool settings = true)
{
  visp_active::Sequence h;
  if (settings)
    h.servo = sc;
  h.points = sc.points;
  vpColVector s, chi;
  sc.project(sc.cdMo, s, chi);
  h.desiredFeatures = s;
  h.desiredDepths = chi;
  h.dt = sc.dt;
  h.latency = sc.cameraLatency;
  h.rate = rate;
  return h;
}
} // namespace visp_active_test
