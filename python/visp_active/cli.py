"""Command line: ``visp-active paper --mode geometric|image --out DIR``.

Exit status: 0 when every case completed, 1 when a case ended early ("target_lost",
"point_behind_camera", "diverged"; its files are still written and metrics.json says which and
why), 2 on bad input (nothing is written).
"""
from __future__ import annotations

import argparse
import sys
import time

from .config import ConfigError
from .experiment import MODES, PaperExperiment


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="visp-active", description="IBVS coupled with active structure from motion")
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="the paper's four-case experiment (Fig. 1)")
    paper.add_argument("--mode", choices=MODES, default="geometric", help="feature source (default: geometric)")
    paper.add_argument("--out", required=True, help="output folder (created if missing)")
    paper.add_argument("--config", help="TOML scenario (keys as in data/paper.toml; default: the paper's)")
    paper.add_argument("--initial-pose", nargs=6, type=float, metavar=("TX", "TY", "TZ", "RX", "RY", "RZ"),
                       help="initial cMo: metres and theta-u degrees")
    paper.add_argument("--camera-rate", type=float, metavar="HZ",
                       help="image mode: frames per second (default 60, camera.rate)")
    paper.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                       help="progress bar on stderr (default: when stderr is a terminal)")
    return parser


def _run_paper(args) -> int:
    try:
        exp = PaperExperiment.from_config(args.config, initial_pose=args.initial_pose, mode=args.mode,
                                          camera_rate=args.camera_rate)
    except ConfigError as err:
        print(f"visp-active: {err}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    exp.run(progress=args.progress)
    wall = time.perf_counter() - start
    paths = exp.save(args.out)
    metrics = exp.metrics()["cases"]
    print(f"{'case':<12}{'nu_final/nu0':>13}{'t_nu_1pct':>11}{'z_final':>11}{'t_z_10pct':>11}{'t_switch':>10}"
          f"{'v_max':>8}{'w_max':>8}  status")
    fmt = lambda x, spec: "-" if x is None else format(x, spec)  # noqa: E731
    for key, m in metrics.items():
        print(f"{key + ' ' + m['name']:<12}{m['nu_final'] / m['nu0']:>13.2e}{fmt(m['t_nu_1pct'], '.3f'):>11}"
              f"{m['z_final']:>11.2e}{fmt(m['t_z_10pct'], '.3f'):>11}{fmt(m['t_switch'], '.3f'):>10}"
              f"{m['v_max']:>8.3f}{m['w_max']:>8.3f}  {m['status']}")
    print(f"simulated {len(metrics)} cases in {wall:.2f} s; wrote {', '.join(str(p) for p in paths.values())}")
    failed = [k for k, m in metrics.items() if m["status"] != "completed"]
    for k in failed:
        print(f"visp-active: case {k} ended early: {metrics[k]['status']}: {metrics[k]['message']}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "paper":
        return _run_paper(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
