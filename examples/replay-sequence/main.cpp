// replay-sequence: a recording folder (docs/recordings.md) read by visp_active::Sequence::load and
// run through the controller offline by visp_active::SequenceReplay, with the settings the
// recording carries (the defaults of data/paper.toml when it has none): what `visp-active replay
// DIR` does, from C++.
//
//   replay-sequence DIR
//
// Prints what the servo did: frames delivered, final nu, the estimated inverse depths against the
// truth of poses.csv when there is one, and the servo's status. Exit status 0 when the replay ran
// (whatever the servo's status), 2 for bad arguments or a recording it refuses (the message names
// the file and the row).
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

#include <visp_active/recording/Sequence.h>
#include <visp_active/vision/SequenceReplay.h>

int main(int argc, char **argv)
{
  if (argc != 2) {
    std::cerr << "usage: replay-sequence DIR\n";
    return 2;
  }
  try {
    const visp_active::Sequence sequence = visp_active::Sequence::load(argv[1]);
    visp_active::SequenceReplay replay(sequence); // case 1: the active law with the observer
    const visp_active::ReplayLog &log = replay.run();
    const size_t last = log.size() - 1, n = log.pointCount;
    std::cout << "replay-sequence: " << sequence.periodCount() << " periods, " << log.framesDelivered << " of "
              << sequence.frameCount() << " frames delivered, nu -> " << log.nu[last] << ", status "
              << log.status << (sequence.servo ? " (the recorded settings)" : " (the default settings)") << "\n";
    for (size_t i = 0; i < n; ++i) {
      std::cout << "  point " << i << ": chi_hat " << log.chiHat[n * last + i];
      if (std::isfinite(log.chi[n * last + i]))
        std::cout << " 1/m, truth " << log.chi[n * last + i];
      std::cout << " 1/m\n";
    }
  } catch (const std::invalid_argument &err) { // a recording it cannot read or replay
    std::cerr << "replay-sequence: " << err.what() << "\n";
    return 2;
  }
  return 0;
}
