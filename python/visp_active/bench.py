"""Benchmarks, measured in one process so that the figures compare: ``visp-active bench``.

Each figure is the median over repeats, with the spread (min, max). Speed is measured here, never
in the tests.
"""
from __future__ import annotations

import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ._simulation import Case, CaseSimulation, Scenario
from .config import load_config
from .experiment import PaperExperiment

STEPS = 2000  # the first 2 s of case 1: the active phase, where the step does the most


def _summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "repeats": len(values)}


def image_loop(repeats: int = 5, duration: float = 3.0, rate: float = 60.0, search_window: bool = False) -> dict:
    """Closed-loop image mode, case 1, one thread: frames rendered and detected per second of wall
    time with the control steps in between (1 kHz), and the share of the time in each part.

    ``search_window``: search each frame first in the window around the corners the controller
    predicts (at the decimation the predicted tag's size allows), the whole image when the tag is not
    there; False (the comparison): always the whole image at detector.decimation."""
    from ._vision import ImageSensor

    config = load_config(camera_rate=rate, mode="image")
    config.scenario.duration = duration
    config.image.search_window = search_window
    fps, in_window, shares = [], [], {"render": [], "detect": [], "control": []}
    for _ in range(repeats):
        sensor = ImageSensor(config.image, config.scenario.camera, config.scenario.points)
        sim = CaseSimulation(config.scenario, Case.ACTIVE, sensor)
        start = time.perf_counter()
        sim.run()
        wall = time.perf_counter() - start
        fps.append(sensor.frames / wall)
        in_window.append(sensor.window_detections / sensor.frames)
        shares["render"].append(sensor.render_seconds / wall)
        shares["detect"].append(sensor.detect_seconds / wall)
        shares["control"].append(1 - (sensor.render_seconds + sensor.detect_seconds) / wall)
    return {
        "fps": _summary(fps),
        "share": {k: statistics.median(v) for k, v in shares.items()},
        "found_in_window": statistics.median(in_window),
        "resolution": [config.scenario.camera.width, config.scenario.camera.height],
        "camera_rate": rate,
        "control_rate": 1 / config.scenario.dt,
    }


def step_vs_visp(repeats: int = 5) -> dict:
    """Our case-1 step against ViSP's first-order 4-point IBVS step (vpServo, vpFeaturePoint,
    vpSimulatorCamera), same scenario, same process, interleaved repeats."""
    from . import _bench as kernels

    sc = Scenario()
    ours, visp = [], []
    for _ in range(repeats):
        ours += kernels.active_step_seconds(sc, STEPS, 1)
        visp += kernels.visp_ibvs_step_seconds(sc, STEPS, 1)
    return {"ours_s": _summary(ours), "visp_s": _summary(visp),
            "ratio": statistics.median(ours) / statistics.median(visp)}


BOUNDED_STEPS = 1000  # the first second of the Viper's default run: the orbit within the joint box
REFERENCE_VISP_STEP_S = 8.93e-6  # ViSP's vpServo step on the reference machine (docs/performance.md)


def bounded_step(repeats: int = 5) -> dict:
    """ActiveServo::update alone per bounded period (the orbit, the arm's bounds and the projection)
    on the Viper 850's default scenario, beside ViSP's vpServo step in the same run (interleaved
    repeats), and scaled to the reference machine by that step."""
    from . import _bench as kernels

    sc = load_config({"robot.kind": "viper850"}).scenario
    bounded, visp = [], []
    for _ in range(repeats):
        bounded += kernels.bounded_period_seconds(sc, BOUNDED_STEPS, 1)
        visp += kernels.visp_ibvs_step_seconds(Scenario(), STEPS, 1)
    median, visp_median = statistics.median(bounded), statistics.median(visp)
    return {"bounded_s": _summary(bounded), "visp_s": _summary(visp), "ratio": median / visp_median,
            "at_reference_s": median * REFERENCE_VISP_STEP_S / visp_median}


class BenchError(RuntimeError):
    """A benchmark that cannot run as asked (the --mvtb-python interpreter, for instance)."""


PROBE_START_S = 30.0  # --mvtb-python: seconds to answer as a Python interpreter
PROBE_RUN_S = 600.0  # and to import the toolbox and time its steps


def _bounded_run(cmd: list[str], stdin: str, timeout: float) -> subprocess.CompletedProcess:
    """subprocess.run with a timeout that holds: the command runs in a session of its own and, past
    ``timeout``, the whole session is killed (a shell script's children too, which would keep
    the pipes open and make run() wait for them forever)."""
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(stdin, timeout=timeout)
    except BaseException:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.communicate()
        raise
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def mvtb_step_seconds(python: str | None, repeats: int = 5, steps: int = 200) -> dict | None:
    """Peter Corke's machinevision-toolbox-python IBVS step (graphics off) on the same scenario,
    timed in the interpreter ``python`` (a venv with the toolbox: ``make bench-venv``), or None
    without one. BenchError when that interpreter cannot run or lacks the toolbox."""
    if python is None:
        return None
    sc = Scenario()
    s_star, _ = sc.project(sc.cdMo)
    job = {"points": np.asarray(sc.points).tolist(), "s_star": np.asarray(s_star).tolist(),
           "wMc0": np.linalg.inv(np.asarray(sc.cMo)).tolist(), "dt": sc.dt, "repeats": repeats, "steps": steps}
    probe = Path(__file__).with_name("mvtb_probe.py")
    try:  # first, in a few seconds: is it a Python interpreter at all (a script that hangs is not)
        check = _bounded_run([python, "-I", "-c", "import sys; print(sys.version_info[0])"], "", PROBE_START_S)
        if check.returncode != 0 or check.stdout.strip() != "3":
            raise BenchError(f"--mvtb-python {python}: not a Python 3 interpreter (exit {check.returncode})")
        proc = _bounded_run([python, str(probe)], json.dumps(job), PROBE_RUN_S)
    except FileNotFoundError:
        raise BenchError(f"--mvtb-python {python}: no such interpreter (make bench-venv creates "
                         f".venv-bench/bin/python)") from None
    except PermissionError:
        raise BenchError(f"--mvtb-python {python}: not executable") from None
    except OSError as err:
        raise BenchError(f"--mvtb-python {python}: cannot run it ({err.strerror})") from None
    except subprocess.TimeoutExpired as err:
        raise BenchError(f"--mvtb-python {python}: no answer within {err.timeout:g} s; stopped") from None
    try:
        out = json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        raise BenchError(f"--mvtb-python {python}: the probe failed (exit {proc.returncode}): "
                         f"{proc.stderr.strip()[-800:]}") from None
    if "error" in out:
        raise BenchError(f"--mvtb-python {python}: {out['error']} (make bench-venv installs it in .venv-bench)")
    return {**_summary(out["times"]), "toolbox_version": out["version"], "python": out["python"]}


def paper_wall(repeats: int = 5) -> dict:
    """Wall time of the whole paper experiment (four cases, geometric mode) run from Python."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        PaperExperiment().run(progress=False)
        times.append(time.perf_counter() - start)
    return _summary(times)


def _wall(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - start


def import_time(repeats: int = 5) -> dict:
    """Wall time of ``import visp_active`` in a fresh interpreter, beside ``import numpy`` measured
    the same way and alternately (a load on the machine falls on both): the interpreter's own start
    is in both, so their difference is what visp_active adds. ``core_s``: up to the first use of
    ActiveServo, which loads the core extension and its ViSP libraries."""
    ours, numpy_s, core = [], [], []
    for _ in range(repeats):
        numpy_s.append(_wall([sys.executable, "-c", "import numpy"]))
        ours.append(_wall([sys.executable, "-c", "import visp_active"]))
        core.append(_wall([sys.executable, "-c", "import visp_active; visp_active.ActiveServo"]))
    return {"visp_active_s": _summary(ours), "numpy_s": _summary(numpy_s), "core_s": _summary(core),
            "extra_s": statistics.median(ours) - statistics.median(numpy_s)}


def paper_cli_wall(repeats: int = 5) -> dict:
    """Wall time of ``visp-active paper --out DIR`` (geometric: the four cases, every file and
    fig1.png), a fresh process each time, as a user waits for it."""
    times = []
    with tempfile.TemporaryDirectory(prefix="visp-active-bench-") as tmp:
        for k in range(repeats):
            times.append(_wall([sys.executable, "-m", "visp_active.cli", "paper", "--out", f"{tmp}/paper{k}"]))
    return _summary(times)


def scaling(points=(4, 16, 64, 256), repeats: int = 3, steps: int = 1000) -> dict[int, dict]:
    """Seconds per case-1 step with N points on a grid filling the tag's square."""
    from . import _bench as kernels

    return {n: _summary(kernels.active_step_seconds(kernels.grid_scenario(n), steps, repeats)) for n in points}


def _example_spec(scenarios: int, mode: str = "geometric", base: dict | None = None) -> dict:
    """The example study (data/batch-example.toml) cut to its first ``scenarios``, metrics only, in
    ``mode`` with ``base`` added to its [base]: the canonical spec the batch figures run."""
    from importlib import resources

    from .studies.spec import StudySpec

    spec = StudySpec.from_file(resources.files("visp_active") / "data" / "batch-example.toml").canonical()
    spec["study"].update({"scenarios": scenarios, "series": [], "mode": mode})
    spec["base"].update(base or {})
    return StudySpec.from_dict(spec).canonical()


def _study_rate(spec: dict, workers: int) -> float:
    """Case runs per second of wall time of one Study.run of ``spec`` on ``workers`` processes."""
    from .study import Study

    start = time.perf_counter()
    Study.from_spec(spec).run(workers=workers, progress=False)
    return spec["study"]["scenarios"] * len(spec["study"]["cases"]) / (time.perf_counter() - start)


def batch(repeats: int = 5, scenarios: int = 100, workers: int | None = None) -> dict:
    """The example study's first ``scenarios`` scenarios (data/batch-example.toml, four cases each,
    early stop, metrics only): case runs per second of wall time on ``workers`` processes (default:
    the cores), and the efficiency, that rate over what the cores would give running the same case
    runs one after the other in one process (cores / time per case run)."""
    from .studies.runners import run_scenario

    spec = _example_spec(scenarios)
    cores = workers or os.cpu_count() or 1
    runs = scenarios * len(spec["study"]["cases"])
    rates, singles = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        for i in range(scenarios):
            run_scenario(spec, i)
        singles.append((time.perf_counter() - start) / runs)
        rates.append(_study_rate(spec, cores))
    single = statistics.median(singles)
    return {"runs_per_s": _summary(rates), "single_run_s": _summary(singles), "workers": cores, "scenarios": scenarios,
            "efficiency": statistics.median(rates) / (cores / single)}


# The study summarize is timed on: the example's box of initial poses and a choice of observer.alpha
SUMMARY_SPEC = {"study": {"scenarios": 1000, "seed": 7, "cases": [1, 2, 3, 4]},
                "base": {"simulation.duration": 12.0},
                "vary": {"poses.initial": {"low": [-0.05, -0.05, 0.55, -20, -20, -45],
                                           "high": [0.05, 0.05, 0.8, 20, 20, 45]},
                         "observer.alpha": {"values": [250.0, 500.0, 1000.0]}}}


def synthetic_study(out: str | Path, spec: dict | None = None, seed: int = 0):
    """A study folder (study.json, runs.jsonl) of ``spec`` (default SUMMARY_SPEC) with every
    scenario recorded, made without running them: scenario 0 is run once and each record is its
    metrics with the times and errors scaled by seeded log-normal factors, 2 % of case 2's runs
    not converged and 1 % of case 3's diverged; valid records of the spec, which batch and
    summarize read as any other. Returns the StudySpec."""
    from . import _io
    from .studies.runners import run_scenario
    from .studies.spec import StudySpec

    spec = StudySpec.from_dict(spec or SUMMARY_SPEC)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    template = run_scenario(spec.canonical(), 0)
    rng = np.random.default_rng(seed)
    lines = []
    for i in range(spec.total):
        record = json.loads(json.dumps(template))
        record["scenario"] = i
        record["parameters"].update(spec.parameters(i))
        for case, m in record["cases"].items():
            for key in ("t_nu_1pct", "t_z_10pct", "z_final", "nu_final"):
                if m[key] is not None:
                    m[key] *= float(rng.lognormal(0.0, 0.3))
            if case == "2" and rng.random() < 0.02:
                m.update(converged=False, t_nu_1pct=None, nu_final=m["nu0"] * 0.1)
            if case == "3" and rng.random() < 0.01:
                m.update(status="diverged", message="|u| above the divergence bound at t = 1.2 s", converged=False)
        lines.append(json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n")
    _io.write_text(out / "study.json", json.dumps({"hash": spec.hash(), "spec": spec.canonical()}, indent=1) + "\n")
    _io.write_text(out / _io.MARKER, json.dumps({"kind": "study"}) + "\n")
    _io.write_text(out / "runs.jsonl", "".join(lines))
    return spec


def summarize_wall(repeats: int = 5, scenarios: int = 1000, baseline_scenarios: int = 10) -> dict:
    """Wall time of ``visp-active summarize DIR`` (a fresh process: imports, runs.parquet,
    summary.json, summary.png and report.html) over a synthetic study (synthetic_study) of
    ``scenarios`` x 4 cases, plain and with ``--claims --by observer.alpha``; beside it, alternately,
    the same command over ``baseline_scenarios`` (what a summary costs whatever its size: the
    interpreter, the imports, the figure), and the ratio of the two."""
    times = {"wall_s": [], "claims_by_s": [], "baseline_s": []}
    with tempfile.TemporaryDirectory(prefix="visp-active-bench-") as tmp:
        spec = {**SUMMARY_SPEC, "study": {**SUMMARY_SPEC["study"], "scenarios": scenarios}}
        synthetic_study(f"{tmp}/large", spec)
        synthetic_study(f"{tmp}/small", {**spec, "study": {**spec["study"], "scenarios": baseline_scenarios}})
        command = [sys.executable, "-m", "visp_active.cli", "summarize"]
        for _ in range(repeats):
            times["baseline_s"].append(_wall(command + [f"{tmp}/small"]))
            times["wall_s"].append(_wall(command + [f"{tmp}/large"]))
            times["claims_by_s"].append(_wall(command + [f"{tmp}/large", "--claims", "--by", "observer.alpha"]))
    return {**{k: _summary(v) for k, v in times.items()}, "rows": scenarios * 4, "baseline_rows": baseline_scenarios * 4,
            "ratio": statistics.median(times["wall_s"]) / statistics.median(times["baseline_s"])}


IMAGE_SCENARIOS = 10  # batch_image's study: 40 case runs of 12 s at 30 Hz, about 5 s on two cores


def batch_image(repeats: int = 3, scenarios: int = IMAGE_SCENARIOS, rate: float = 30.0,
                workers: int | None = None) -> dict:
    """The example study's first ``scenarios`` scenarios in image mode, frames rendered and detected at
    ``rate`` per second (camera.rate), four cases each: case runs per second of wall time on
    ``workers`` processes (default: the cores)."""
    spec = _example_spec(scenarios, "image", {"camera.rate": rate})
    cores = workers or os.cpu_count() or 1
    rates = [_study_rate(spec, cores) for _ in range(repeats)]
    return {"runs_per_s": _summary(rates), "workers": cores, "scenarios": scenarios, "camera_rate": rate}


DASK_START_S = 120.0  # seconds for a local scheduler and its workers to come up: only a hang guard


class LocalDaskProcesses:
    """A real Dask cluster on this machine, as a user starts one: a ``dask scheduler`` and
    ``workers`` ``dask worker`` processes of ``threads`` threads each (this interpreter's ``python -m
    dask``, so they import this visp_active), the scheduler on 127.0.0.1 at a free port
    (``--port 0``, read back from its ``--scheduler-file``). Each process leads a process group of
    its own, so that a kill of its group takes what it started (the nanny's worker process,
    multiprocessing's resource tracker); they stay in this session, whose share of the cores Linux's
    autogroup scheduling gives them under a load, as it gives the local pool's processes (in a
    session of their own, each would get a share as large as this whole session's). ``env``: variables added to every process's environment;
    ``worker_args``: more arguments of ``dask worker``; ``workers = 0``: a scheduler alone (a cluster that
    never gets a worker).

    A context manager: entering waits until every worker has joined and imported visp_active's
    study module and extension (a warm cluster); leaving kills every process group and waits for them. BenchError when
    the cluster does not come up within DASK_START_S, with the end of its logs."""

    def __init__(self, workers: int = 2, threads: int = 1, env: dict | None = None, worker_args: tuple = ()):
        self.count, self.threads, self.worker_args = workers, threads, tuple(worker_args)
        self.env = {**os.environ, **(env or {})}
        self.scheduler = None
        self.workers: list[subprocess.Popen] = []
        self.address = ""

    def _start(self, args: list[str], log: str) -> subprocess.Popen:
        with open(Path(self.folder.name) / log, "wb") as out:
            return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=out, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=self.env, cwd=self.folder.name, process_group=0)

    def logs(self) -> str:
        """The end of every process's log, for a failure's message."""
        return "\n".join(f"{p.name}: {p.read_text(errors='replace')[-1500:]}"
                         for p in sorted(Path(self.folder.name).glob("*.log")))

    def __enter__(self) -> "LocalDaskProcesses":
        self.folder = tempfile.TemporaryDirectory(prefix="visp-active-dask-")
        try:
            info = Path(self.folder.name) / "scheduler.json"
            self.scheduler = self._start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                          "--scheduler-file", str(info)], "scheduler.log")
            deadline = time.monotonic() + DASK_START_S
            while not self.address:
                if self.scheduler.poll() is not None or time.monotonic() > deadline:
                    raise BenchError(f"the Dask scheduler did not start:\n{self.logs()}")
                try:
                    self.address = json.loads(info.read_text())["address"]
                except (FileNotFoundError, ValueError, KeyError):
                    time.sleep(0.05)
            for k in range(self.count):
                self.workers.append(self._start(["worker", "--scheduler-file", str(info), "--nthreads",
                                                 str(self.threads), "--no-dashboard", *self.worker_args],
                                                f"worker{k}.log"))
            join = ("import sys\nfrom distributed import Client\n"
                    "with Client(sys.argv[1], timeout=sys.argv[3]) as c:\n"
                    "    if int(sys.argv[2]): c.wait_for_workers(int(sys.argv[2]), timeout=float(sys.argv[3]))\n"
                    "    c.run(lambda: __import__('visp_active.studies.runners') and __import__('visp_active._simulation'))\n")
            try:
                subprocess.run([sys.executable, "-c", join, self.address, str(self.count), str(DASK_START_S)],
                               check=True, capture_output=True, timeout=2 * DASK_START_S, env=self.env)
            except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as err:
                raise BenchError(f"the Dask workers did not join ({err}):\n{self.logs()}") from None
        except BaseException:
            self.__exit__()
            raise
        return self

    def groups(self) -> list[int]:
        """The process groups of the scheduler and the workers (each its leader's pid)."""
        return [p.pid for p in [self.scheduler, *self.workers] if p is not None]

    def alive(self) -> list[int]:
        """The processes of those groups still running, from /proc (a zombie, dead and waiting for
        init to reap it, is not)."""
        groups, pids = set(self.groups()), []
        for entry in os.scandir("/proc"):
            try:
                fields = Path(entry.path, "stat").read_text().rsplit(")", 1)[1].split()  # after the name
            except (OSError, IndexError):  # not a process, or one that just ended
                continue
            if fields[0] != "Z" and int(fields[2]) in groups:
                pids.append(int(entry.name))
        return pids

    def kill(self, worker: int) -> None:
        """kill -9 of worker ``worker``'s process group: the nanny and its worker process, gone for good."""
        os.killpg(self.workers[worker].pid, signal.SIGKILL)

    def __exit__(self, *exc) -> None:
        for pgid in self.groups():
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for p in [self.scheduler, *self.workers]:
            if p is not None:
                p.wait()
        deadline = time.monotonic() + DASK_START_S  # their children, killed with them, end at once
        while self.alive() and time.monotonic() < deadline:
            time.sleep(0.05)
        self.folder.cleanup()


_TIMED_STUDY = """
import json, sys, time
from visp_active.study import Study
spec, workers, client = json.loads(sys.argv[1]), int(sys.argv[2]), sys.argv[3] or None
if client:
    import distributed  # noqa: F401  (0.4 to 1 s, once a process, as the interpreter's start: not timed)
start = time.perf_counter()
Study.from_spec(spec).run(workers=workers, client=client, progress=False)
print(time.perf_counter() - start)
"""


def _timed_study(spec: dict, workers: int, client: str | None = None) -> float:
    """Seconds of one Study.run of ``spec`` in a fresh process (on ``workers`` local processes, or on
    the Dask scheduler at ``client``), as a script running it waits: the pool's start or the
    client's connection included; the interpreter's start and the import of distributed not."""
    proc = subprocess.run([sys.executable, "-c", _TIMED_STUDY, json.dumps(spec), str(workers), client or ""],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise BenchError(f"a timed study failed (exit {proc.returncode}): {proc.stderr.strip()[-800:]}")
    return float(proc.stdout.split()[-1])


def dask_efficiency(repeats: int = 3, scenarios: int = 100, workers: int = 2) -> dict:
    """The example study's first ``scenarios`` scenarios (four cases each, metrics only) on a real
    local Dask cluster (LocalDaskProcesses: a ``dask scheduler`` and ``workers`` ``dask worker``
    processes of one thread each, started once, warm) and on the local pool of as many processes,
    each run a fresh process (_timed_study), the two alternately so that a load on the machine falls
    on both: case runs per second of each, and the efficiency, the median over the pairs of Dask's
    rate over the pool's beside it."""
    spec = _example_spec(scenarios)
    runs = scenarios * len(spec["study"]["cases"])
    pool, dask = [], []
    with LocalDaskProcesses(workers) as cluster:
        for _ in range(repeats):
            pool.append(runs / _timed_study(spec, workers))
            dask.append(runs / _timed_study(spec, workers, cluster.address))
    return {"pool_runs_per_s": _summary(pool), "dask_runs_per_s": _summary(dask), "workers": workers,
            "scenarios": scenarios, "efficiency": statistics.median(d / p for d, p in zip(dask, pool))}


def run_all(repeats: int = 5, batch_scenarios: int = 100, mvtb_python: str | None = None) -> dict:
    """Every figure, with the summary keys of the issue: step_ratio_vs_visp, step_speedup_vs_mvtb,
    image_fps (whole-image search), image_fps_roi (predicted-window search), paper_wall_s (the
    simulation from Python), paper_cli_wall_s (the command, files and figure included), import_s
    (import visp_active, beside import_numpy_s), scaling (N -> seconds per step), batch_runs_per_s
    and batch_efficiency, summarize_4000_s (summarize_wall), dask_efficiency (the same study on two
    local Dask workers over the local pool of two processes) and batch_runs_per_s_image (image mode
    at 30 Hz, at most IMAGE_SCENARIOS scenarios), these two over at most 3 repeats; the toolbox's
    step only with ``mvtb_python``, its interpreter."""
    mvtb = mvtb_step_seconds(mvtb_python, repeats)  # first: a wrong interpreter fails before the long figures
    step = step_vs_visp(repeats)
    bounded = bounded_step(repeats)
    loop = image_loop(repeats)
    loop_roi = image_loop(repeats, search_window=True)
    wall = paper_wall(repeats)
    cli_wall = paper_cli_wall(repeats)
    imports = import_time(repeats)
    scale = scaling(repeats=max(3, repeats // 2))
    study = batch(repeats, batch_scenarios)
    summary = summarize_wall(repeats)
    dask = dask_efficiency(min(repeats, 3), batch_scenarios)
    image = batch_image(min(repeats, 3), min(batch_scenarios, IMAGE_SCENARIOS))
    return {
        "step_ratio_vs_visp": step["ratio"],
        "bounded_step_us": bounded["at_reference_s"] * 1e6,
        "step_speedup_vs_mvtb": None if mvtb is None else mvtb["median"] / step["ours_s"]["median"],
        "image_fps": loop["fps"]["median"],
        "image_fps_roi": loop_roi["fps"]["median"],
        "paper_wall_s": wall["median"],
        "paper_cli_wall_s": cli_wall["median"],
        "import_s": imports["visp_active_s"]["median"],
        "import_numpy_s": imports["numpy_s"]["median"],
        "scaling": {str(n): v["median"] for n, v in scale.items()},
        "batch_runs_per_s": study["runs_per_s"]["median"],
        "batch_efficiency": study["efficiency"],
        "summarize_4000_s": summary["wall_s"]["median"],
        "dask_efficiency": dask["efficiency"],
        "batch_runs_per_s_image": image["runs_per_s"]["median"],
        "details": {"step": step, "bounded_step": bounded, "mvtb_step_s": mvtb, "image_loop": loop, "image_loop_roi": loop_roi,
                    "paper_wall_s": wall, "paper_cli_wall_s": cli_wall, "import": imports,
                    "scaling_s": {str(n): v for n, v in scale.items()}, "batch": study,
                    "summarize": summary, "dask": dask, "batch_image": image},
    }
