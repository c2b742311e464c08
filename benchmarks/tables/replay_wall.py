"""Wall time of replaying examples/replay-log (issue 19: at most 2 s, files and figure included).

    python benchmarks/tables/replay_wall.py [--repeats 5] [--recording examples/replay-log]

Each repeat runs, in fresh processes and alternately (a load on the machine falls on both):
`visp-active replay RECORDING --out OUT` (reading the recording, detecting its frames, the
replay, replay.csv, metrics.json and replay.png) and, as the baseline, `visp-active replay --help`
(the interpreter and the command line's imports, what any command costs). Prints the median,
min and max of each, and the ratio of the medians.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

from visp_active.bench import _wall

ROOT = Path(__file__).resolve().parents[2]  # the checkout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--recording", default=str(ROOT / "examples" / "replay-log"))
    args = parser.parse_args()
    command = [sys.executable, "-m", "visp_active.cli", "replay"]
    replay, baseline = [], []
    with tempfile.TemporaryDirectory(prefix="visp-active-replay-") as tmp:
        for k in range(args.repeats):
            baseline.append(_wall(command + ["--help"]))
            replay.append(_wall(command + [args.recording, "--out", f"{tmp}/out{k}"]))
            if not (Path(tmp) / f"out{k}" / "replay.png").is_file():
                raise SystemExit(f"replay wrote no replay.png in {tmp}/out{k}")
    print(f"{'':46}{'median':>9}{'min':>9}{'max':>9}")
    for label, times in ((f"replay {args.recording} (s)", replay), ("baseline: replay --help (s)", baseline)):
        print(f"{label[-46:]:46}{statistics.median(times):9.3f}{min(times):9.3f}{max(times):9.3f}")
    print(f"{'ratio replay / baseline':46}{statistics.median(replay) / statistics.median(baseline):9.2f}")


if __name__ == "__main__":
    main()
