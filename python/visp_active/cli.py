"""Command line: ``visp-active paper|batch|summarize|compare|bench|replay``.

Exit statuses (visp_active._errors): 0 done (``paper``: every case completed and converged), 1 a
named outcome (``paper``: a case ended early, "unreachable", "target_lost", "point_behind_camera",
"diverged", "joint_limit", "singularity", or completed without converging; its files are still
written and metrics.json says which and why; ``replay``: never, what the servo did is in its
metrics.json), 2 bad input (nothing is written; ``replay``: a malformed recording, its file and
row named), 3 the environment failed (a disk, a permission, a scheduler), 4 an internal error,
130 / 143 interrupted.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from contextlib import nullcontext

from . import __version__, _errors, _io
from ._errors import say, show
from .config import ConfigError
from .experiment import MODES, PaperExperiment

ROBOTS = ("free_camera", "viper850", "afma6")


class _Parser(argparse.ArgumentParser):
    """argparse, with its refusals printed through say(): an argument holding a newline or an
    escape sequence is echoed escaped, on its line (status 2)."""

    def error(self, message: str):
        for line in self.format_usage().rstrip("\n").splitlines():
            say(line)
        say(f"{self.prog}: error: {message}")
        raise SystemExit(_errors.BAD_INPUT)


# the integer arguments' bounds, checked by config.integer (the one parser of integers with bounds)
# before anything runs: argparse reads the digits (type=int), the command checks the value
INTEGER_ARGUMENTS = {"workers": ("--workers", 1, 2**31 - 1), "repeats": ("--repeats", 1, 10**6),
                     "batch_scenarios": ("--batch-scenarios", 1, 10**6)}


def _check_integers(args) -> None:
    from .config import integer

    for name, (option, low, high) in INTEGER_ARGUMENTS.items():
        value = getattr(args, name, None)
        if value is not None:
            try:
                integer(value, low, high)
            except ValueError as err:
                raise ConfigError(f"{option}: {err}") from None


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="visp-active", description="IBVS coupled with active structure from motion")
    parser.add_argument("--version", action="version", version=f"visp-active {__version__}")
    parser.add_argument("--debug", action="store_true", help="print the traceback of an internal error")
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="the paper's four-case experiment (Fig. 1)")
    paper.add_argument("--mode", choices=MODES, default="geometric", help="feature source (default: geometric)")
    paper.add_argument("--out", required=True, help="output folder (created if missing)")
    paper.add_argument("--config", help="TOML scenario (keys as in data/paper.toml; default: the paper's)")
    paper.add_argument("--initial-pose", nargs=6, type=float, metavar=("TX", "TY", "TZ", "RX", "RY", "RZ"),
                       help="initial cMo: metres and theta-u degrees")
    paper.add_argument("--robot", choices=ROBOTS, help="robot carrying the camera (default: the configuration's robot.kind)")
    paper.add_argument("--camera-rate", type=float, metavar="HZ",
                       help="frames per second: image mode's camera.rate, or geometric mode's exact features "
                            "(camera.geometric_rate; default: the configuration's)")
    paper.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                       help="progress bar on stderr (default: when stderr is a terminal)")
    paper.add_argument("--record", metavar="DIR",
                       help="also record each case as a sequence, DIR/case1 ... DIR/case4 (docs/recordings.md)")
    batch = sub.add_parser("batch", help="a study over many scenarios: parallel, resumable (runs.jsonl)")
    batch.add_argument("--spec", required=True, help="study spec (TOML: [study], [base], [vary]; data/batch-example.toml)")
    batch.add_argument("--out", required=True, help="study folder: runs.jsonl, runs.parquet, summary.json, summary.png, "
                                                    "report.html")
    batch.add_argument("--workers", type=int, help="local processes (default: the cores)")
    batch.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler, tcp://HOST:PORT, instead of local processes")
    batch.add_argument("--no-worker-timeout", type=float, default=60.0, metavar="S",
                       help="with --scheduler: end (exit 3) once the cluster has had no worker this long (default 60)")
    batch.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                       help="progress bar on stderr (default: when stderr is a terminal)")
    summarize = sub.add_parser("summarize", help="runs.parquet, summary.json, summary.png and report.html of a study folder")
    summarize.add_argument("out", metavar="DIR", help="the study folder (a partial batch works)")
    summarize.add_argument("--claims", action="store_true",
                           help="evaluate the claims (visp_active.sweep.CLAIMS) over the scenarios")
    summarize.add_argument("--by", metavar="KEY",
                           help="the figure per value of a varied key, or per quartile of a number ('poses.initial[2]')")
    summarize.add_argument("--figure-format", default="png", metavar="FORMATS",
                           help="summary.png and, comma-separated, summary.pdf and summary.svg (e.g. png,pdf,svg)")
    compare = sub.add_parser("compare", help="study B against study A over the same draws, scenario by scenario")
    compare.add_argument("a", metavar="DIR_A", help="study folder A (the reference; a partial batch works)")
    compare.add_argument("b", metavar="DIR_B", help="study folder B: A's spec with a [base] setting changed")
    compare.add_argument("--out", required=True,
                         help="output folder (new, empty or an earlier comparison's, replaced whole): compare.json, "
                              "compare.parquet, compare.png, report.html")
    compare.add_argument("--by", metavar="KEY",
                         help="compare.png: one line per value of a varied key (per quartile of a number; a vector's "
                              "component as KEY[j])")
    replay = sub.add_parser("replay", help="a recorded sequence through the observer and the controller, offline")
    replay.add_argument("sequence", metavar="DIR", help="the recording (sequence.toml, frames.csv, twists.csv, ...)")
    replay.add_argument("--out", required=True, help="output folder: replay.csv, metrics.json, replay.png")
    replay.add_argument("--config", help="TOML of the controller's and the detector's keys of data/paper.toml")
    replay.add_argument("--case", type=int, choices=(1, 2, 3, 4), default=1,
                        help="the law and depths of the paper's case (default 1: active, observer)")
    bench = sub.add_parser("bench", help="benchmarks (closed-loop image throughput, ...)")
    bench.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    bench.add_argument("--repeats", type=int, default=5, help="repeats per figure (default 5)")
    bench.add_argument("--batch-scenarios", type=int, default=100, metavar="N",
                       help="scenarios of the example study timed for batch_runs_per_s (default 100)")
    bench.add_argument("--mvtb-python", metavar="PATH",
                       help="interpreter with machinevision-toolbox-python, for figure (b) "
                            "(make bench-venv creates .venv-bench/bin/python); without it (b) is not measured")
    return parser


def _row(label: str, summary: dict | None, scale: float = 1.0, fmt: str = ".2f") -> str:
    if summary is None:
        return f"{label:<52}{'not measured (--mvtb-python)':>30}"
    return (f"{label:<52}{summary['median'] * scale:>10{fmt}}{summary['min'] * scale:>10{fmt}}"
            f"{summary['max'] * scale:>10{fmt}}")


def _run_bench(args) -> int:
    from . import bench

    if args.json is not None:
        try:  # before the run: a path that cannot be written fails now, not after minutes of figures
            _io.check_file_target(args.json, "--json")
        except ValueError as err:
            say(f"visp-active: {err}")
            return 2
    try:
        figures = bench.run_all(args.repeats, args.batch_scenarios, args.mvtb_python)
    except bench.BenchError as err:
        say(f"visp-active bench: {err}")
        return 2
    d = figures["details"]
    w, h = d["image_loop"]["resolution"]
    show(f"{'figure':<52}{'median':>10}{'min':>10}{'max':>10}")
    show(_row("(a) our case-1 step (us)", d["step"]["ours_s"], 1e6))
    show(_row("    ViSP vpServo 4-point IBVS step (us)", d["step"]["visp_s"], 1e6))
    show(f"    ratio ours / ViSP{figures['step_ratio_vs_visp']:>43.2f}")
    show(_row("    a bounded period on the Viper 850, the servo alone (us)", d["bounded_step"]["bounded_s"], 1e6))
    show(f"    at the reference machine's speed (x 8.93 us / ViSP's step){figures['bounded_step_us']:>4.1f}")
    show(_row("(b) machinevision-toolbox IBVS step (us)", d["mvtb_step_s"], 1e6))
    if figures["step_speedup_vs_mvtb"] is not None:
        show(f"    speed-up of ours{figures['step_speedup_vs_mvtb']:>44.0f}x")
    def shares(loop: dict) -> str:
        share = loop["share"]
        return (f"    shares: render {share['render']:.0%}, detect {share['detect']:.0%}, "
                f"control and the rest {share['control']:.0%}")

    show(_row(f"(c) image loop {w}x{h}, frames/s, 1 thread", d["image_loop"]["fps"], 1, ".1f"))
    show(shares(d["image_loop"]))
    show(_row("    searching the predicted window first (ROI)", d["image_loop_roi"]["fps"], 1, ".1f"))
    show(shares(d["image_loop_roi"]) + f", {d['image_loop_roi']['found_in_window']:.1%} found in the window")
    show(_row("(d) paper experiment, 4 cases, geometric (s)", d["paper_wall_s"], 1, ".3f"))
    show(_row("    visp-active paper --out DIR, files and fig1.png (s)", d["paper_cli_wall_s"], 1, ".3f"))
    show(_row("(g) import visp_active, fresh interpreter (s)", d["import"]["visp_active_s"], 1, ".3f"))
    show(_row("    import numpy, the same way (s)", d["import"]["numpy_s"], 1, ".3f"))
    show(f"    visp_active over numpy (s){d['import']['extra_s']:>34.3f}")
    show(_row("    import visp_active and use ActiveServo (loads core) (s)", d["import"]["core_s"], 1, ".3f"))
    base = d["scaling_s"]["4"]["median"]
    for n, v in d["scaling_s"].items():
        show(_row(f"(e) step with N = {n} points (us), x{v['median'] / base:.1f} of N = 4", v, 1e6))
    b = d["batch"]
    show(_row(f"(f) batch, {b['scenarios']} scenarios x 4 cases on {b['workers']} processes, case runs/s",
               b["runs_per_s"], 1, ".1f"))
    show(_row("    one case run alone (ms)", b["single_run_s"], 1e3))
    show(f"    efficiency (runs/s over cores / single-run time){figures['batch_efficiency']:>12.2f}")
    sm = d["summarize"]
    show(_row(f"(h) summarize, {sm['rows']} rows, a fresh process (s)", sm["wall_s"], 1, ".3f"))
    show(_row("    with --claims --by observer.alpha (s)", sm["claims_by_s"], 1, ".3f"))
    show(_row(f"    baseline: summarize, {sm['baseline_rows']} rows (s)", sm["baseline_s"], 1, ".3f"))
    show(f"    ratio {sm['rows']} rows / {sm['baseline_rows']} rows{sm['ratio']:>34.2f}")
    k = d["dask"]
    show(_row(f"(i) the batch of (f) on Dask, {k['workers']} local workers of 1 thread, case runs/s",
               k["dask_runs_per_s"], 1, ".1f"))
    show(_row(f"    the local pool beside it, {k['workers']} processes, case runs/s", k["pool_runs_per_s"], 1, ".1f"))
    show(f"    dask_efficiency (Dask / pool, median of {k['dask_runs_per_s']['repeats']} pairs)"
          f"{figures['dask_efficiency']:>21.2f}")
    i = d["batch_image"]
    show(_row(f"(j) batch, image mode at {i['camera_rate']:g} Hz, {i['scenarios']} scenarios x 4 cases on "
               f"{i['workers']} processes, case runs/s", i["runs_per_s"], 1, ".1f"))
    if args.json:
        _io.write_text(args.json, json.dumps(figures, indent=2) + "\n")
        say(f"wrote {args.json}", sys.stdout)
    return 0


def _run_paper(args) -> int:
    from .analysis.text import NEVER

    try:
        exp = PaperExperiment.from_config(args.config, initial_pose=args.initial_pose, mode=args.mode,
                                          camera_rate=args.camera_rate, robot=args.robot)
    except ConfigError as err:
        say(f"visp-active: {err}")
        return 2
    if exp.unused_keys:  # a configuration holds every key: those this mode does not read, said once
        say(f"visp-active: {args.mode} mode does not read {', '.join(exp.unused_keys)} (from {args.config})", sys.stdout)
    try:
        _io.check_apart([(args.out, "--out"), (args.record, "--record")], [(args.config, "--config")])
        target = _io.OutputSet(args.out, kind="paper")  # checked and locked before anything runs
    except ValueError as err:
        say(f"visp-active: {err}")
        return 2
    record = None
    if args.record is not None:
        try:
            record = _io.OutputSet(args.record, "--record", kind="recording")
        except ValueError as err:
            target.discard()
            say(f"visp-active: {err}")
            return 2
    start = time.perf_counter()
    with target, record or nullcontext():
        exp.run(progress=args.progress, record=record)
        wall = time.perf_counter() - start
        paths = exp.save(target)
        recorded = ""
        if record is not None and exp.recorded:
            folder = record.publish()
            recorded = f"; recorded {', '.join(str(folder / f'case{c}') for c in exp.recorded)}"
        elif record is not None:  # no case ran a control period (an unreachable pose)
            record.discard()
            recorded = "; nothing recorded (no case ran a control period)"
    metrics = exp.metrics()["cases"]
    columns = [("case", 12, None), ("nu_final/nu0", 13, ".2e"), ("t_nu_1pct", 10, ".3f"), ("z_final", 10, ".2e"),
               ("t_z_10pct", 10, ".3f"), ("t_switch", 9, ".3f"), ("v_max", 9, ".3g"), ("w_max", 9, ".3g")]
    show(" ".join(f"{name:<{w}}" if fmt is None else f"{name:>{w}}" for name, w, fmt in columns) + "  status")
    times = {"t_nu_1pct", "t_z_10pct"}  # None: never reached; the others: none (no switch in cases 2-4)
    cell = lambda x, name, spec, w: f"{(NEVER if name in times else '-') if x is None else format(x, spec):>{w}}"  # noqa: E731
    for key, m in metrics.items():
        ratio = m["nu_final"] / m["nu0"] if m["nu_final"] is not None and m["nu0"] else None
        values = [ratio, m["t_nu_1pct"], m["z_final"], m["t_z_10pct"], m["t_switch"], m["v_max"], m["w_max"]]
        status = m["status"] + ("" if m["converged"] or m["status"] != "completed" else ", not converged")
        show(" ".join([f"{key + ' ' + m['name']:<12}"] + [cell(v, name, fmt, w) for v, (name, w, fmt) in zip(values, columns[1:])])
              + f"  {status}")
    say(f"simulated {len(metrics)} cases in {wall:.2f} s; wrote {', '.join(str(p) for p in paths.values())}"
        f"{recorded}", sys.stdout)
    failed = [k for k, m in metrics.items() if m["status"] != "completed"]
    for k in failed:
        say(f"visp-active: case {k} ended early: {metrics[k]['status']}: {metrics[k]['message']}")
    unconverged = [k for k, m in metrics.items() if m["status"] == "completed" and not m["converged"]]
    tolerance = exp.scenario.converged_tolerance
    for k in unconverged:
        m = metrics[k]
        say(f"visp-active: case {k} completed but did not converge: nu_final = "
            f"{m['nu_final'] / m['nu0']:.2e} nu0 > simulation.converged_tolerance = {tolerance:g}")
    failed += unconverged
    return 1 if failed else 0


def _print_summary(doc: dict) -> None:
    """The outcome table (a column per case, [95 % intervals]), the paired ratios and the claims."""
    from .analysis.claims import CLAIMS_FLOOR_NOTE, claim_lines
    from .analysis.summary import outcome_table, paired_lines
    from .analysis.text import aligned

    if doc["cases"]:
        for line in aligned(*outcome_table(doc)):
            show(line)
        show("fractions [95 % Wilson interval], medians [95 % bootstrap interval]; never = the duration; converged: "
              "nu_final <= simulation.converged_tolerance nu0 (runs.parquet 'converged'); reached 1e-4: nu_final <= "
              "1e-4 nu0 ('reached_1e-4')")
    for line in paired_lines(doc):
        show(line)
    if "claims" in doc:
        show("claims: the fraction of scenarios meeting each [95 % Wilson interval]")
        show(CLAIMS_FLOOR_NOTE)
        for line in claim_lines(doc["claims"]):
            show("  " + line)


def _run_batch(args) -> int:
    from .study import Study

    study = None
    try:
        _io.check_apart([(args.out, "--out")], [(args.spec, "--spec")])
        study = Study.from_spec(args.spec)
        if not (args.no_worker_timeout > 0 and math.isfinite(args.no_worker_timeout)):
            raise ConfigError(f"--no-worker-timeout: expected a positive number of seconds, got {args.no_worker_timeout!r}")
        study.run(out=args.out, workers=args.workers, client=args.scheduler, progress=args.progress,
                  no_worker_timeout=args.no_worker_timeout)
    except ConfigError as err:
        say(f"visp-active: {err}")
        return 2
    except (KeyboardInterrupt, _errors.Interrupted) as err:
        status = err.status if isinstance(err, _errors.Interrupted) else _errors.SIGINT
        if study is None:
            say("visp-active: interrupted")
            return status
        done = len(study.records) if study.records else _done_in(args.out)
        say(f"visp-active: interrupted: {done} of {study.spec.total} scenarios done; run the same command to resume")
        return status
    doc = study.summary()
    _print_summary(doc)
    runs = doc["done"] * len(study.spec.cases)
    last = study.last_run
    resumed = f"{last['found']} found done, " if last["found"] else ""
    stopped = sum(m.get("early_stop") is True for r in study.records.values() for m in r["cases"].values())
    say(f"{doc['done']} of {doc['scenarios']} scenarios ({resumed}{last['ran']} run in {last['seconds']:.1f} s; "
        f"{runs} case runs, {stopped} stopped early once converged; {doc['failed']} scenarios with a case that did "
        f"not complete); wrote {args.out}/runs.jsonl, runs.parquet, summary.json, summary.png, report.html", sys.stdout)
    if args.scheduler:
        died = sum(any(m["status"] == "worker_died" for m in r["cases"].values()) for r in study.records.values())
        say(f"Dask: {_count(last['workers_lost'], 'worker')} lost, {_count(last['retried'], 'task')} retried, "
            f"{_count(died, 'scenario')} recorded worker_died (killing its worker each time it ran)", sys.stdout)
    return 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _done_in(out) -> int:
    """How many scenarios a study folder's journal holds (0 when it cannot be read)."""
    from pathlib import Path

    from .studies.journal import load_records

    try:
        return len(load_records(Path(out))[1])
    except (ConfigError, OSError):
        return 0


def _run_summarize(args) -> int:
    from pathlib import Path

    from .analysis.summary import write_summary

    formats = tuple(f.strip() for f in args.figure_format.split(","))
    out = _io.check_path_text(args.out, "DIR")
    try:
        # the study's own lock before its journal is read: a batch still writing it is refused
        with _io.output_lock(out.absolute(), "summarize") if out.is_dir() else nullcontext():
            doc = write_summary(out, claims=args.claims, by=args.by, formats=formats)
    except ConfigError as err:
        say(f"visp-active: {err}")
        return 2
    _print_summary(doc)
    figures = ", ".join(f"summary.{f}" for f in dict.fromkeys(("png", *formats)))
    say(f"{doc['done']} of {doc['scenarios']} scenarios; wrote {args.out}/runs.parquet, summary.json, {figures}, "
        f"report.html", sys.stdout)
    return 0


def _run_compare(args) -> int:
    from .analysis.compare import HEADLINE, Comparison, converged_text, interval_text, p_text

    _io.check_apart([(args.out, "--out")], [(args.a, "DIR_A"), (args.b, "DIR_B")])
    target = _io.OutputSet(args.out, "--out", kind="compare")  # locked before the journals are read
    with target:
        comparison = Comparison.from_folders(args.a, args.b)  # refusals: ConfigError, exit 2 (main)
        paths = comparison.write(target, by=args.by)
    s = comparison.summary
    changed = ", ".join(f"{k} {v['a']} -> {v['b']}" for k, v in s["differences"].items())
    show(f"B against A: {changed}; {s['matched']} of {s['scenarios']} scenarios matched "
          f"(done: A {s['a']['done']}, B {s['b']['done']})")
    show(f"{'case':<12}{'metric':<14}{'pairs':>6}  {'median B/A [95 %]':<28}{'B lower':>8}{'B higher':>9}"
          f"{'equal':>6}{'sign p':>9}")
    for case, d in s["per_case"].items():
        if case in comparison.identical:
            continue
        for m in (m for m in HEADLINE if m in d["metrics"]):
            doc = d["metrics"][m]
            show(f"{case + ' ' + d['name']:<12}{m:<14}{doc['pairs']:>6}  {interval_text(doc['ratio']):<28}"
                  f"{doc['b_lower']:>8}{doc['b_higher']:>9}{doc['equal']:>6}{p_text(doc['sign_test_p']):>9}")
        c = d["converged"]
        show(f"{'':<12}{'converged':<14}A {converged_text(c, 'a')}, B {converged_text(c, 'b')}; A only {c['a_only']}, "
              f"B only {c['b_only']}; p {p_text(c['sign_test_p'])}")
    if comparison.identical:
        show(comparison.identical_text())
    say(f"times never reached count as the duration; every metric in compare.json; wrote "
        f"{', '.join(str(p) for p in paths.values())}", sys.stdout)
    return 0


IMPLAUSIBLE_DT_S = 1e-4  # a recorded control period under this (10 kHz) is said: no arm's loop is that fast


def _run_replay(args) -> int:
    from .recording import Sequence

    _io.check_apart([(args.out, "--out")], [(args.sequence, "the recording"), (args.config, "--config")])
    sequence = Sequence.load(args.sequence)  # ConfigError (status 2) naming the file and row
    sequence.check_replay(args.config, case=args.case)  # the inputs checked: a refused one leaves nothing
    if sequence.dt < IMPLAUSIBLE_DT_S:  # valid, and said: a unit mistaken reads so
        say(f"visp-active: note: {args.sequence}: control.dt = {sequence.dt:g} s, a loop at {1 / sequence.dt:.3g} Hz; "
            f"times written in s under units.time = \"ms\" read so")
    target = _io.OutputSet(args.out, kind="replay")  # locked before the replay runs
    with target:
        result = sequence.replay(args.config, case=args.case)
        paths = result.save(target)
    m = result.metrics()
    f = m["frames"]
    show(f"{m['periods']} periods ({m['duration']:.3f} s), frames: {f['recorded']} recorded, {f['delivered']} "
          f"delivered, {f['missed']} without the tag, {f['skipped']} after the target was lost; servo "
          f"{m['status']}{': ' + m['message'] if m['message'] else ''}, phase {m['phase_final']} at the end")
    show(f"{'point':<7}{'chi_hat (1/m)':>15}" + (f"{'chi (1/m)':>12}{'Z_hat - Z (m)':>15}" if result.has_truth else ""))
    for i, chi_hat in enumerate(result.chi_hat[-1]):
        truth = f"{result.chi[-1, i]:>12.5g}{result.depth_error[-1, i]:>15.3e}" if result.has_truth else ""
        show(f"{i:<7}{chi_hat:>15.5g}{truth}")
    say(f"replayed case {args.case} in {result.seconds:.2f} s; wrote {', '.join(str(p) for p in paths.values())}",
        sys.stdout)
    return 0


COMMANDS = {"paper": _run_paper, "batch": _run_batch, "summarize": _run_summarize, "compare": _run_compare,
            "bench": _run_bench, "replay": _run_replay}


def main(argv: list[str] | None = None) -> int:
    """Runs a command and returns its exit status (see the module docstring): whatever goes wrong
    ends in one line on stderr and a status that says what kind of thing it was."""
    restore_output = _errors.tolerate_leaving_readers() if argv is None else None  # `visp-active ... | head`
    try:
        return _main(argv)
    finally:
        if restore_output is not None:
            restore_output()


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)  # a wrong argument: the usage line and one line through say(), status 2
    restore = None
    import threading

    if threading.current_thread() is threading.main_thread():
        restore = _errors.install_signal_handlers()  # the first SIGINT/SIGTERM interrupts, later ones wait for it
    try:
        _check_integers(args)
        return COMMANDS[args.command](args)
    except (ConfigError, _io.BadPath) as err:  # BadPath: a path found unusable later (a file added while it ran)
        say(f"visp-active: {err}")
        return _errors.BAD_INPUT
    except KeyboardInterrupt:
        say("visp-active: interrupted")
        return _errors.SIGINT
    except _errors.Interrupted as err:
        say(f"visp-active: {err}")
        return err.status
    except _errors.EnvironmentFailure as err:
        say(f"visp-active: {err}")
        return _errors.ENVIRONMENT
    except OSError as err:
        message = _errors.environment_message(err)
        if message is None:
            return _errors.internal_error(err, "visp-active", args.debug)
        say(f"visp-active: {message}")
        return _errors.ENVIRONMENT
    except Exception as err:  # a bug: one line and the log, the traceback with --debug
        return _errors.internal_error(err, "visp-active", args.debug)
    finally:
        if restore is not None:
            restore(exiting=argv is None)  # the program (not a caller's main([...])) exits with the first's status


if __name__ == "__main__":
    sys.exit(main())
