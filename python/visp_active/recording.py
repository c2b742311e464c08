"""Recorded sequences (docs/recordings.md): read a recording folder, replay it through the observer
and the controller offline, and see what they would have done.

>>> seq = Sequence.load("examples/replay-log")
>>> result = seq.replay()                 # the settings it ran with; or a TOML file, a dict, a ServoSettings
>>> result.chi_hat[-1], result.depth_error[-1]
>>> result.plot("replay.png")             # the estimate against the truth, the excitation, the commands

The format has one reader, validator and writer, in C++ (visp_active::Sequence::load, validate,
save, and SequenceRecorder), which this module binds: a C++ user reads and writes the same files
with the same errors, which name the file and the row (1 for the first row under the header) or
the key.
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from . import _io
from ._core import ControlLaw, DepthSource, ServoSettings
from ._recording import Sequence as _Sequence
from .config import ConfigError, load_config, read_toml

__all__ = ["Sequence", "ReplayResult", "REPLAY_KEYS"]

TWIST_COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")
# the sections of data/paper.toml a replay takes from --config: the controller's and the detector's
REPLAY_KEYS = ("observer", "control", "active", "switching", "tracking", "limits", "detector")
CASES = {1: (ControlLaw.ACTIVE, DepthSource.OBSERVER), 2: (ControlLaw.CLASSICAL, DepthSource.OBSERVER),
         3: (ControlLaw.CLASSICAL, DepthSource.CONSTANT), 4: (ControlLaw.CLASSICAL, DepthSource.EXTERNAL)}
PHASES = ("norm", "align", "classical")


class Sequence(_Sequence):
    """A recording (docs/recordings.md) as visp_active._recording.Sequence holds it, in SI units and
    pixels: ``Sequence.load(folder)`` reads one, ``replay()`` runs it through the controller.

    Made with no arguments it is empty, for a caller to fill (its fields are the C++ struct's)."""

    @classmethod
    def load(cls, folder: str | Path) -> "Sequence":
        """Reads a recording folder: sequence.toml, frames.csv, twists.csv and, when it is there,
        poses.csv (C++'s Sequence::load, the one reader of the format). ConfigError (a ValueError)
        naming the file, the row or key and what is wrong."""
        try:  # str(Path): the folder as Python names it in the messages and metrics.json ("rec", not "./rec/")
            return cls(_Sequence.load(str(Path(folder))))
        except ValueError as err:
            raise ConfigError(str(err)) from None

    def save(self, folder: str | Path) -> None:
        """Writes the sequence as a recording folder (C++'s Sequence::save): load() of it gives it
        back. ConfigError for a sequence validate() refuses, OSError when a file cannot be written."""
        try:
            _Sequence.save(self, os.fspath(folder))
        except ValueError as err:
            raise ConfigError(str(err)) from None

    def replay(self, settings=None, *, case: int = 1) -> "ReplayResult":
        """Runs the sequence through ActiveServo (SequenceReplay, in C++) and returns what it did.

        ``settings``: None (the settings the servo ran with, ``self.servo``; the defaults of
        data/paper.toml for a recording without them), a ServoSettings (a Scenario is one), or a
        TOML file or dict of data/paper.toml's keys in the sections REPLAY_KEYS (the controller's
        and the detector's), which change those the recording carries (the recording gives the
        rest, and control.dt). ``case``: the law and
        depth source of the paper's case (1 active, 2 observer, 3 chi*, 4 the truth of poses.csv).
        ConfigError for settings or a sequence the replay cannot take (naming the file and row)."""
        replay = self._replayer(settings, case)
        start = time.perf_counter()
        try:
            log = replay.run()
        except ValueError as err:  # frames.csv row N: ...
            raise ConfigError(f"{self.folder or 'sequence'}/{err}") from None
        return ReplayResult(self, replay, log, case, time.perf_counter() - start)

    def check_replay(self, settings=None, *, case: int = 1) -> None:
        """The checks replay() makes before it runs (the settings, the case, what the servo needs of
        the recording), without running: ConfigError as replay() raises it. What only a run meets
        (an image that cannot be decoded) is replay()'s to say."""
        self._replayer(settings, case)

    def _replayer(self, settings, case: int):
        from ._vision import DetectorSettings, SequenceReplay

        if case not in CASES:
            raise ConfigError(f"case must be 1, 2, 3 or 4, got {case!r}")
        servo, detector, window = replay_settings(settings, self.servo)
        law, depth = CASES[case]
        try:
            return SequenceReplay(self, servo, law, depth, detector or DetectorSettings(), window)
        except ValueError as err:
            raise ConfigError(f"{self.folder or 'sequence'}: {err}") from None


def replay_settings(settings=None, recorded: ServoSettings | None = None) -> tuple[ServoSettings, Any, bool]:
    """(ServoSettings, DetectorSettings or None, search_window) from what Sequence.replay takes, over
    the ``recorded`` settings (a recording's [servo]; None: the defaults); ConfigError for a key
    outside REPLAY_KEYS (the recording's camera, target and dt are its own)."""
    if settings is None:
        return recorded if recorded is not None else ServoSettings(), None, True
    if isinstance(settings, ServoSettings):
        try:
            settings.validate()
        except ValueError as err:
            raise ConfigError(f"settings: {err}") from None
        return settings, None, True
    if isinstance(settings, dict):
        source, table = "settings", settings
    elif isinstance(settings, (str, Path)):
        source, table = str(settings), read_toml(settings)
    else:
        raise ConfigError(f"settings: a ServoSettings, a TOML file or a dict, got {type(settings).__name__}")
    from .config import flatten_table

    flat = flatten_table(table, source)
    for key in flat:
        if key.split(".")[0] not in REPLAY_KEYS:
            raise ConfigError(f"{source}: key '{key}': a replay takes the controller's and the detector's keys "
                              f"([{'], ['.join(REPLAY_KEYS)}]); the recording gives the camera, the target, the "
                              f"desired features, the latency and control.dt")
    mode = "image" if any(key.startswith("detector.") for key in flat) else "geometric"
    if recorded is not None:  # the file's keys change the recorded ones
        flat = {**recorded.key_values, **flat}
    config = load_config(flat, source=source, mode=mode)
    if mode == "geometric":
        return config.scenario, None, True
    return config.scenario, config.image.detector, config.image.search_window


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _list_or_none(values: np.ndarray) -> list | None:
    return [float(v) for v in values] if np.all(np.isfinite(values)) else None


class ReplayResult:
    """What the controller did over a replayed sequence, one row per control period (twists.csv):
    numpy arrays t, period, frame, phase, active, indicator, sigma_squared, nu, chi_hat (K x N),
    chi (K x N, the truth of poses.csv; NaN without it), depth_error (K x N, Z_hat - Z in m),
    features (K x 2N), command (K x 6, what it would have sent) and twist (K x 6, what the robot
    executed); metrics(), plot(), save()."""

    def __init__(self, sequence: Sequence, replay, log, case: int, seconds: float):
        self.sequence, self.case, self.seconds = sequence, case, seconds
        for name in ("t", "period", "frame", "phase", "active", "indicator", "sigma_squared", "nu", "chi_hat", "chi",
                     "features", "command", "twist"):
            setattr(self, name, getattr(log, name))
        with np.errstate(divide="ignore", invalid="ignore"):
            self.depth_error = 1 / self.chi_hat - 1 / self.chi
        self.status, self.message = log.status, log.message
        self.frames = {"recorded": sequence.frame_count, "delivered": log.frames_delivered,
                       "missed": log.frames_missed, "skipped": log.frames_skipped, "pending": log.frames_pending}
        switching = replay.servo.switching
        self.t_switch, self.t_classical = _finite(switching.switch_time), _finite(switching.classical_time)

    @property
    def has_truth(self) -> bool:
        """True when poses.csv gave the true depths (at the last period)."""
        return bool(len(self.t)) and bool(np.all(np.isfinite(self.chi[-1])))

    def metrics(self) -> dict:
        """The metrics.json document: the replay's figures, the final estimate, and with poses.csv
        the final depth error per point (Z_hat - Z, m; and chi - chi_hat, 1/m), |z| = |chi - chi_hat|
        at the first period and at the end, and t_z_10pct (the first time |z| < 10 % of its first
        value, as metrics.json of ``paper``); None for never or not available."""
        doc = {
            "sequence": self.sequence.folder,
            "case": self.case,
            "periods": len(self.t),
            "duration": float(self.t[-1]) if len(self.t) else 0.0,
            "frames": self.frames,
            "status": self.status,
            "message": self.message,
            "phase_final": PHASES[int(self.phase[-1])] if len(self.t) else None,
            "t_switch": self.t_switch,
            "t_classical": self.t_classical,
            "nu_final": _finite(self.nu[-1]) if len(self.t) else None,
            "sigma_squared_final": _finite(self.sigma_squared[-1]) if len(self.t) else None,
            "chi_hat_final": _list_or_none(self.chi_hat[-1]) if len(self.t) else None,
            "replay_s": self.seconds,
        }
        if self.has_truth:
            z = np.linalg.norm(self.chi - self.chi_hat, axis=1)
            below = np.nonzero(z < 0.1 * z[0])[0] if np.isfinite(z[0]) else np.zeros(0, int)
            doc.update({
                "chi_final": _list_or_none(self.chi[-1]),
                "depth_error_final": _list_or_none(self.depth_error[-1]),
                "inverse_depth_error_final": _list_or_none(self.chi[-1] - self.chi_hat[-1]),
                "z0": _finite(z[0]),
                "z_final": _finite(z[-1]),
                "t_z_10pct": float(self.t[below[0]]) if below.size else None,
            })
        return doc

    def write_csv(self, path: str | Path) -> None:
        """replay.csv: one row per period: t, period, frame, phase, active, indicator, sigma2, nu,
        chi_hat_i, chi_i (with poses.csv), then the command (cmd_vx ... cmd_wz) and the executed
        twist (vx ... wz); every value the shortest text that reads back as the same double."""
        n = self.chi_hat.shape[1]
        columns = {"t": self.t, "period": self.period, "frame": self.frame.astype(np.int8),
                   "phase": self.phase.astype(np.int8), "active": self.active.astype(np.int8),
                   "indicator": self.indicator, "sigma2": self.sigma_squared, "nu": self.nu}
        columns.update({f"chi_hat_{i}": self.chi_hat[:, i] for i in range(n)})
        if self.has_truth:
            columns.update({f"chi_{i}": self.chi[:, i] for i in range(n)})
        columns.update({f"cmd_{c}": self.command[:, j] for j, c in enumerate(TWIST_COLUMNS)})
        columns.update({c: self.twist[:, j] for j, c in enumerate(TWIST_COLUMNS)})
        _io.write_csv(path, columns)

    def plot(self, path: str | Path | None = None):
        """(a) the estimated inverse depths against the truth, (b) the excitation sigma^2 with the
        periods the active term was on, (c) |v| and (d) |w| of the commands against the executed
        twist. Returns the matplotlib Figure; with ``path``, also writes it (atomically)."""
        from . import plots

        return plots.replay(self, path)

    def save(self, out: str | Path | _io.OutputSet) -> dict[str, Path]:
        """Writes replay.csv, metrics.json and replay.png to ``out``, published whole (_io.OutputSet,
        kind "replay"): the folder holds the previous set or this one, never a mix."""
        target = out if isinstance(out, _io.OutputSet) else _io.OutputSet(out, "out", kind="replay")
        with target:
            tmp = target.tmp
            self.write_csv(tmp / "replay.csv")
            _io.write_text(tmp / "metrics.json", json.dumps(self.metrics(), indent=2) + "\n")
            self.plot(tmp / "replay.png")
            folder = target.publish("replay")
        return {name: folder / name for name in ("replay.csv", "metrics.json", "replay.png")}


def recording_header(scenario, camera, rate: float) -> _Sequence:
    """The header of a recording of a run of ``scenario`` (a Scenario): the camera's intrinsics
    (a CameraSettings), its ``rate`` (frames per second; 0: every control period), the latency,
    dt, the servo's settings, the points and the desired features and depths at poses.desired."""
    h = _Sequence()
    for key in ("px", "py", "u0", "v0", "width", "height"):
        setattr(h, key, getattr(camera, key))
    h.rate, h.latency, h.dt = rate, scenario.camera_latency, scenario.dt
    h.servo = scenario  # its ServoSettings: the settings the replay runs
    h.points = scenario.points
    h.desired_features, h.desired_depths = scenario.project(scenario.cdMo)
    return h
