"""Command line: ``visp-active paper --mode geometric|image --out DIR``.

Exit status: 0 when every case completed, 1 when a case ended early ("target_lost",
"point_behind_camera", "diverged"; its files are still written and metrics.json says which and
why), 2 on bad input (nothing is written).
"""
from __future__ import annotations

import argparse
import json
import sys
import time

from . import _io, bench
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
    bench = sub.add_parser("bench", help="benchmarks (closed-loop image throughput, ...)")
    bench.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    bench.add_argument("--repeats", type=int, default=5, help="repeats per figure (default 5)")
    return parser


def _run_bench(args) -> int:
    if args.repeats < 1:
        print("visp-active: --repeats must be at least 1", file=sys.stderr)
        return 2
    loop = bench.image_loop(repeats=args.repeats)
    fps, share = loop["fps"], loop["share"]
    w, h = loop["resolution"]
    print(f"{'figure':<44}{'median':>10}{'min':>10}{'max':>10}")
    print(f"{f'image loop, {w}x{h}, frames/s (1 thread)':<44}{fps['median']:>10.1f}{fps['min']:>10.1f}"
          f"{fps['max']:>10.1f}")
    print(f"  time shares: render {share['render']:.0%}, detect {share['detect']:.0%}, "
          f"control and the rest {share['control']:.0%} (camera {loop['camera_rate']:g} Hz, "
          f"control {loop['control_rate']:g} Hz)")
    if args.json:
        _io.write_text(args.json, json.dumps({"image_fps": fps["median"], "image_loop": loop}, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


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
    if args.command == "bench":
        return _run_bench(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
