"""The paper's four-case experiment (Sect. IV) as an object: run(), metrics(), plot_*(), save()."""
from __future__ import annotations

import json
import threading
from concurrent.futures import ThreadPoolExecutor, wait
from contextlib import nullcontext
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from . import _io
from . import plots
from ._progress import ProgressBar
from ._robots import robot_kind_name
from ._simulation import Case, CaseSimulation, Scenario
from .config import ConfigError, image_settings, load_config, scenario_to_toml
from .results import CASE_NAMES, CaseResult

__all__ = ["PaperExperiment"]

MODES = ("geometric", "image")
CSV_COLUMNS = "case,t,nu,z_norm,phase,active,nu_true,frame,vx,vy,vz,wx,wy,wz"  # cases.csv
_CHUNK = 500  # control steps between progress updates


class PaperExperiment:
    """Cases 1 (active), 2 (observer), 3 (constant), 4 (truth) from the same initial conditions.

    >>> exp = PaperExperiment().run()
    >>> exp.results[1].nu          # numpy array, one sample per control step
    >>> exp.plot_fig1("fig1.png")

    The loops run in C++ (one thread per case, the GIL released); Python stores and plots.
    """

    CASES = (1, 2, 3, 4)

    def __init__(self, scenario: Scenario | None = None, mode: str = "geometric",
                 image=None):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
        self.scenario = scenario if scenario is not None else Scenario()
        self.scenario.validate()
        self.mode = mode
        if image is not None:
            image.validate()
        self._image = image
        if mode == "image":
            check_image_mode(self.scenario, self.image)
        self.results: dict[int, CaseResult] = {}
        self._recorded: list[int] = []
        self.unused_keys: list[str] = []  # from_config: the configuration's keys this mode does not read

    @property
    def image(self):
        """The ImageSettings of image mode (visp_active._vision): the defaults, made when first
        asked for, unless the constructor was given some."""
        if self._image is None:
            self._image = image_settings()
        return self._image

    @property
    def camera_rate(self) -> float:
        """The frames per second of this mode's sensor: image mode's camera.rate, geometric mode's
        camera.geometric_rate (0: a measurement every control period)."""
        return self.image.rate if self.mode == "image" else self.scenario.geometric_rate

    @classmethod
    def from_config(cls, path: str | Path | None = None, *, initial_pose: Sequence[float] | None = None,
                    mode: str = "geometric", camera_rate: float | None = None,
                    robot: str | None = None) -> "PaperExperiment":
        """From a TOML file (keys as in data/paper.toml; missing keys keep the defaults); ``robot``:
        "free_camera" or "viper850" (robot.kind)."""
        config = load_config(path, initial_pose=initial_pose, camera_rate=camera_rate, robot=robot, mode=mode)
        try:
            exp = cls(config.scenario, mode=mode, image=config.image if mode == "image" else None)
        except ValueError as err:
            raise ConfigError(f"{path if path is not None else 'defaults'}: {err}") from None
        exp.unused_keys = config.unused(mode)
        return exp

    def _sensor(self):
        if self.mode == "image":
            from ._vision import ImageSensor

            return ImageSensor(self.image, self.scenario.camera, self.scenario.points)
        return None  # geometric: exact features at camera.geometric_rate (late by camera.latency, CaseSimulation)

    def run(self, cases: Iterable[int] = CASES, progress: bool | None = None,
            threads: int | None = None, record: str | Path | _io.OutputSet | None = None) -> "PaperExperiment":
        """Simulates the cases, loops in C++; results land in ``self.results``.

        ``threads``: how many cases run at once, each on its own thread with the GIL released
        (default: all of them; 1 runs them one after the other on this thread, what a worker of a
        study does so that processes do not oversubscribe the cores). ``progress``: a progress bar on
        stderr (default: when stderr is a terminal). ``record``: a folder where each case is recorded
        as a sequence, ``record/case<k>`` (docs/recordings.md: image mode's frames as PNG files,
        geometric mode's as the corners in the pixels of the camera settings), published whole when
        the run ends (_io.OutputSet of kind "recording"; an OutputSet is written, the caller publishes).
        """
        cases = tuple(cases)
        for c in cases:
            if c not in CASE_NAMES:
                raise ValueError(f"unknown case {c!r}: expected some of 1, 2, 3, 4")
        threads = len(cases) if threads is None else threads
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ValueError(f"threads must be a positive integer, got {threads!r}")
        owned = record is not None and not isinstance(record, _io.OutputSet)  # a folder: published here
        target = _io.OutputSet(record, "record", kind="recording") if owned else record
        with target if owned else nullcontext():
            self._run(cases, progress, threads, target)
            if owned and self.recorded:
                target.publish()
            elif owned:  # no case ran a control period (an unreachable pose): nothing to replay
                target.discard()
        return self

    @property
    def recorded(self) -> list[int]:
        """The cases the last run(record=...) recorded: those that ran a control period (a case
        that ran none, at an unreachable pose, records nothing)."""
        return list(self._recorded)

    def _recorder(self, case: int, target: _io.OutputSet | None):
        """The SequenceRecorder of a case into target/case<k>, None when the run is not recorded."""
        if target is None:
            return None
        from ._recording import SequenceRecorder
        from .recording import recording_header

        image = self.mode == "image"
        header = recording_header(self.scenario, self.scenario.camera, self.camera_rate)
        frames = SequenceRecorder.Frames.IMAGES if image else SequenceRecorder.Frames.CORNERS
        return SequenceRecorder(str(target.tmp / f"case{case}"), header, frames)

    def _run(self, cases: tuple[int, ...], progress: bool | None, threads: int, target: _io.OutputSet | None):
        sensors = {c: self._sensor() for c in cases}
        sims = {c: CaseSimulation(self.scenario, Case(c), sensors[c], None, self._recorder(c, target)) for c in cases}
        done = dict.fromkeys(cases, 0)
        stop = threading.Event()  # set when this thread is interrupted: the cases stop at their next chunk

        def drive(c):
            # in chunks of _CHUNK steps (run_steps releases the GIL): a signal, which Python handles
            # in the main thread between them, stops the run within a chunk, not at its end
            while not stop.is_set() and sims[c].run_steps(_CHUNK):
                done[c] += _CHUNK
            done[c] = sims[c].step_count + 1

        total = sum(s.step_count + 1 for s in sims.values())
        with ProgressBar(total=total, desc=f"{self.mode} cases {cases}", unit="step", unit_scale=True,
                         disable=None if progress is None else not progress, leave=False) as bar:
            if threads == 1:
                for c in cases:
                    drive(c)
            else:
                pool = ThreadPoolExecutor(max_workers=threads)
                try:
                    futures = [pool.submit(drive, c) for c in cases]
                    while wait(futures, timeout=0.2).not_done:
                        bar.update(sum(done.values()) - bar.n)
                    for f in futures:
                        f.result()
                except BaseException:  # interrupted (or a case failed): the others stop at their next chunk
                    stop.set()
                    raise
                finally:
                    pool.shutdown(wait=True)  # no thread is left running C++ while the interpreter exits
            bar.update(total - bar.n)
        for c in cases:
            s = sensors[c]
            self.results[c] = CaseResult.from_log(c, sims[c].log, getattr(s, "frames", 0), getattr(s, "detections", 0))
        self._recorded = [c for c in cases if target is not None and sims[c].recorder.period_count > 0]

    def _require(self) -> None:
        if not self.results:
            raise RuntimeError("no results yet: call run() first")

    def metrics(self) -> dict:
        """The metrics.json document: mode, dt, duration and one entry per case."""
        self._require()
        doc = {
            "mode": self.mode,
            "dt": self.scenario.dt,
            "duration": self.scenario.duration,
            "robot": robot_kind_name(self.scenario.robot.kind),
            "cases": {str(c): r.metrics() for c, r in sorted(self.results.items())},
        }
        if self.camera_rate > 0:  # (image mode's always is)
            doc["camera_rate"] = self.camera_rate
        return doc

    def plot_fig1(self, path: str | Path | None = None):
        """The paper's Fig. 1: (a) nu(t), (b) |z(t)|, the switch from (4) to (3) as a dashed blue line.

        Returns the matplotlib Figure; with ``path``, also writes it (atomically).
        """
        self._require()
        return plots.fig1(self.results, path)

    def plot_twist(self, path: str | Path | None = None):
        """Linear and angular speed of the camera per case."""
        self._require()
        return plots.twist(self.results, path)

    def plot_trajectories(self, path: str | Path | None = None):
        """Camera paths of the cases around the target, and image paths of the four corners."""
        self._require()
        s_star, _ = self.scenario.project(self.scenario.cdMo)
        return plots.trajectories(self.results, np.asarray(self.scenario.points), s_star, self.scenario.camera, path)

    def frames(self, case: int = 1) -> dict[str, tuple[float, np.ndarray, np.ndarray | None]]:
        """The views of ``case`` at its first step, at the switch (case 1) and at its last step:
        name -> (t, image, detected corners in pixels or None), re-rendered from the logged poses."""
        self._require()
        r = self.results[case]
        from ._vision import TagScene

        scene = TagScene(self.image.texture, float(2 * self.scenario.points[1][0]), self.scenario.camera)
        cam = self.scenario.camera
        picks = {"first": 0, "last": len(r.t) - 1}
        if r.t_switch is not None:  # the first sample at or after the switch (the last one, when the series stop before)
            picks["switch"] = min(int(np.searchsorted(r.t, r.t_switch)), len(r.t) - 1)
        out = {}
        for name, k in picks.items():
            frames = np.nonzero(r.frame[: k + 1])[0]  # the last measurement at or before k
            detected = None
            if frames.size:
                s = r.s[frames[-1]]
                detected = np.column_stack([cam.px * s[0::2] + cam.u0, cam.py * s[1::2] + cam.v0])
            pose = r.pose[k]
            out[name] = (float(r.t[k]), scene.render(_pose_matrix(pose)), detected)
        return out

    def save_frames(self, out_dir: str | Path, case: int = 1) -> list[Path]:
        """Writes frames/case<case>_<first|switch|last>.png with detected and desired corners drawn."""
        out = Path(out_dir) / "frames"
        out.mkdir(parents=True, exist_ok=True)
        cam = self.scenario.camera
        s_star, _ = self.scenario.project(self.scenario.cdMo)
        desired = np.column_stack([cam.px * s_star[0::2] + cam.u0, cam.py * s_star[1::2] + cam.v0])
        paths = []
        for name, (t, image, detected) in self.frames(case).items():
            path = out / f"case{case}_{name}.png"
            plots.annotated_frame(image, detected, desired, f"case {case}, {name}, t = {t:.3f} s", path)
            paths.append(path)
        return paths

    def write_csv(self, path: str | Path) -> None:
        """One row per case and step: case,t,nu,z_norm,phase,active,nu_true,frame,vx,vy,vz,wx,wy,wz; every
        value written as the shortest text that reads back as the same double (_io.write_csv)."""
        self._require()
        names = CSV_COLUMNS.split(",")
        results = sorted(self.results.items())
        columns = {
            "case": [np.full(len(r.t), c, np.int8) for c, r in results],
            **{name: [getattr(r, name) for _, r in results] for name in ("t", "nu", "z_norm", "nu_true")},
            **{name: [getattr(r, name).astype(np.int8) for _, r in results] for name in ("phase", "active", "frame")},
            **{name: [r.u[:, i] for _, r in results] for i, name in enumerate(names[-6:])},
        }
        _io.write_csv(path, {name: np.concatenate(columns[name]) for name in names})

    def save(self, out_dir: str | Path | _io.OutputSet) -> dict[str, Path]:
        """Writes metrics.json, cases.csv, fig1.png and scenario.toml (the effective settings) to out_dir;
        in image mode also trajectories.png and frames/ (first, switch and last view of case 1), which
        need the time series (not with simulation.record_every = 0).

        The set is published whole (_io.OutputSet): out_dir holds the previous set or this one,
        never a mix; it must be new, empty or an earlier output folder (ValueError otherwise)."""
        self._require()
        target = out_dir if isinstance(out_dir, _io.OutputSet) else _io.OutputSet(out_dir, "out_dir")
        with target:
            written = self._write(target.tmp)
            out = target.publish("paper")
        return {name: out / path.relative_to(target.tmp) for name, path in written.items()}

    def _write(self, out: Path) -> dict[str, Path]:
        paths = {name: out / name for name in ("scenario.toml", "metrics.json", "cases.csv", "fig1.png")}
        image = self.image if self.mode == "image" else None
        _io.write_text(paths["scenario.toml"], scenario_to_toml(self.scenario, image))
        _io.write_text(paths["metrics.json"], json.dumps(_io.json_safe(self.metrics()), indent=2) + "\n")
        self.write_csv(paths["cases.csv"])
        self.plot_fig1(paths["fig1.png"])
        recorded = all(len(r.t) for r in self.results.values())  # simulation.record_every = 0: metrics only
        if self.mode == "image" and recorded:
            paths["trajectories.png"] = out / "trajectories.png"
            self.plot_trajectories(paths["trajectories.png"])
            if 1 in self.results:
                for path in self.save_frames(out):
                    paths[f"frames/{path.name}"] = path
        return paths


def check_image_mode(scenario: Scenario, image) -> None:
    """The tag can be rendered (its texture reads, the points are its corners) and is in the image at
    the desired pose: ValueError naming the key otherwise, before anything runs."""
    texture = Path(image.texture)
    if not texture.is_file() or texture.stat().st_size == 0:
        raise ValueError(f"target.texture: {texture} is not a non-empty file")
    if texture.suffix.lower() not in (".png", ".pgm", ".ppm", ".jpg", ".jpeg", ".bmp"):
        raise ValueError(f"target.texture: {texture} is not an image file (.png, .pgm, .ppm, .jpg, .jpeg or .bmp)")
    from ._vision import ImageSensor

    try:
        ImageSensor(image, scenario.camera, scenario.points)
    except (RuntimeError, ValueError) as err:
        text = str(err)
        key = "target.points" if "target.points" in text else "target.texture"
        raise ValueError(text if text.startswith(key) else f"{key}: {text}") from None
    s_star, _ = scenario.project(scenario.cdMo)
    cam = scenario.camera
    u, v = cam.px * s_star[0::2] + cam.u0, cam.py * s_star[1::2] + cam.v0
    if np.any(u < 0) or np.any(v < 0) or np.any(u > cam.width - 1) or np.any(v > cam.height - 1):
        raise ValueError(f"poses.desired: the tag is not inside the {cam.width}x{cam.height} image at the desired "
                         f"pose: nothing to servo to")


def _pose_matrix(pose: np.ndarray) -> np.ndarray:
    """4x4 cMo from a logged (t, theta-u) row."""
    return Scenario.pose_from_degrees(*pose[:3], *np.degrees(pose[3:]))

