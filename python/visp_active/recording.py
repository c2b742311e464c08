"""Recorded sequences (docs/recordings.md): read a recording folder, replay it through the observer
and the controller offline, and see what they would have done.

>>> seq = Sequence.load("examples/replay-log")
>>> result = seq.replay()                 # the paper's defaults; or a TOML file, a dict, a ServoSettings
>>> result.chi_hat[-1], result.depth_error[-1]
>>> result.plot("replay.png")             # the estimate against the truth, the excitation, the commands

One reader, one parser per file (``_read_header`` for sequence.toml, ``_read_table`` for the CSV
files): it parses the files (keys, types, units, columns, cells) and converts to SI units; what the
values must satisfy (stamps in order, periods positive, images that exist, ...) is checked by one
validator, ``Sequence.validate()`` in C++, which a C++ user building a sequence in memory gets too.
Both name the file and the row (1 for the first row under the header) or the key.
"""
from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from . import _io
from ._core import ControlLaw, DepthSource, ServoSettings
from ._recording import Sequence as _Sequence
from .config import ConfigError, parse_number, short, integer, load_config, read_toml

__all__ = ["Sequence", "ReplayResult", "FILES", "REPLAY_KEYS"]

FILES = ("sequence.toml", "frames.csv", "twists.csv", "poses.csv")
VERSION = 1
# [units]: each key's names and their factor to SI (m, rad, s); pixels are the image unit
UNITS = {"length": {"m": 1.0, "mm": 1e-3}, "angle": {"rad": 1.0, "deg": math.pi / 180},
         "time": {"s": 1.0, "ms": 1e-3}, "image": {"px": 1.0}}
HEADER_KEYS = {  # key -> required
    "version": True, "units.length": True, "units.angle": True, "units.time": True, "units.image": True,
    "camera.px": True, "camera.py": True, "camera.u0": True, "camera.v0": True, "camera.width": True,
    "camera.height": True, "camera.rate": False, "camera.latency": False, "target.points": True,
    "desired.features": False, "desired.pose": False, "desired.depths": False, "control.dt": True,
}
TWIST_COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")
POSE_COLUMNS = ("tx", "ty", "tz", "rx", "ry", "rz")
# the sections of data/paper.toml a replay takes from --config: the controller's and the detector's
REPLAY_KEYS = ("observer", "control", "active", "switching", "tracking", "limits", "detector")
CASES = {1: (ControlLaw.ACTIVE, DepthSource.OBSERVER), 2: (ControlLaw.CLASSICAL, DepthSource.OBSERVER),
         3: (ControlLaw.CLASSICAL, DepthSource.CONSTANT), 4: (ControlLaw.CLASSICAL, DepthSource.EXTERNAL)}
PHASES = ("norm", "align", "classical")


def _file_error(path: Path, what: str) -> ConfigError:
    return ConfigError(f"{path}: {what}")


def _read_header(path: Path) -> dict[str, Any]:
    """sequence.toml as {dotted key: value}: every key known, every required one there, each of its
    type; numbers converted to SI by [units]. ConfigError naming the file and the key."""
    flat = {}
    for section, body in read_toml(path).items():  # top-level version, then the tables
        for key, value in (body.items() if isinstance(body, dict) else [(None, body)]):
            flat[section if key is None else f"{section}.{key}"] = value
    for key in flat:
        if key not in HEADER_KEYS:
            raise _file_error(path, f"unknown key '{key}' (known: {', '.join(HEADER_KEYS)})")
    for key, required in HEADER_KEYS.items():
        if required and key not in flat:
            hint = " (each unit is stated: a missing one is not assumed)" if key.startswith("units.") else ""
            raise _file_error(path, f"key '{key}' is missing{hint}")
    if isinstance(flat["version"], bool) or flat["version"] != VERSION:
        raise _file_error(path, f"key 'version': this is visp-active's recording format {VERSION}, got "
                                f"{short(flat['version'])}")
    scale = {}
    for name, names in UNITS.items():
        unit = flat[f"units.{name}"]
        if unit not in names:
            raise _file_error(path, f"key 'units.{name}': one of {', '.join(map(repr, names))}, got {short(unit)}")
        scale[name] = names[unit]
    desired = [k for k in ("desired.features", "desired.pose") if k in flat]
    if len(desired) != 1:
        raise _file_error(path, "give the desired features or the desired pose: one of the keys 'desired.features' "
                                f"and 'desired.pose', {'not both' if desired else 'none is there'}")
    if "desired.pose" in flat and "desired.depths" in flat:
        raise _file_error(path, "key 'desired.depths': the desired pose gives them; leave it out")
    out: dict[str, Any] = {"scale": scale}
    length, time_unit = scale["length"], scale["time"]
    key = ""
    try:
        for key in ("camera.px", "camera.py", "camera.u0", "camera.v0"):
            out[key] = parse_number(flat[key])
        for key in ("camera.width", "camera.height"):
            out[key] = integer(flat[key], 1, 32767)  # TagDetector::kMaxImageSide
        key = "camera.rate"
        out[key] = parse_number(flat[key]) / time_unit if key in flat else None
        key = "camera.latency"
        out[key] = parse_number(flat.get(key, 0)) * time_unit
        key = "control.dt"
        out[key] = parse_number(flat[key]) * time_unit
        key = "target.points"
        points = _rows(flat[key], 3, "[X, Y, Z] points") * length
        out[key] = points
        n = len(points)
        if "desired.features" in flat:
            key = "desired.features"
            out[key] = _rows(flat[key], 2, "[u, v] pixel coordinates", n)
            key = "desired.depths"
            depths = _list(flat[key], n, "a depth per point") if key in flat else []
            out[key] = np.array([parse_number(z) * length for z in depths])
        else:
            key = "desired.pose"
            out[key] = _pose_matrix(_list(flat[key], 6, "tx, ty, tz, rx, ry, rz"), scale)
    except (ValueError, TypeError) as err:
        raise _file_error(path, f"key '{key}': {err}") from None
    return out


def _list(value: Any, count: int | None, what: str) -> list:
    if not isinstance(value, list) or (count is not None and len(value) != count):
        raise ValueError(f"expected {'a list' if count is None else f'{count} values'} ({what}), got {short(value)}")
    return value


def _rows(value: Any, width: int, what: str, count: int | None = None) -> np.ndarray:
    rows = _list(value, count, what)
    if not all(isinstance(r, list) and len(r) == width for r in rows) or not rows:
        raise ValueError(f"expected a list of {what}, got {short(value)}")
    return np.array([[parse_number(c) for c in r] for r in rows], dtype=float).reshape(len(rows), width)


def _pose_matrix(values: list, scale: dict[str, float]) -> np.ndarray:
    from ._simulation import Scenario

    t = [parse_number(v) * scale["length"] for v in values[:3]]
    r = [math.degrees(parse_number(v) * scale["angle"]) for v in values[3:]]
    return Scenario.pose_from_degrees(*t, *r)


def _read_table(path: Path, required: tuple[str, ...], optional: tuple[str, ...] = (),
                text: tuple[str, ...] = ()) -> tuple[dict[str, list], int]:
    """A CSV file with a header row: {column: values} for the columns required and those optional
    that are there, numbers but for the ``text`` ones, and the row count. ConfigError naming the
    file and the row for a missing or unknown column, a row of the wrong width, a cell that is not a
    number; the values themselves are Sequence.validate()'s."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:  # -sig: a spreadsheet's byte-order mark
            rows = list(csv.reader(f))
    except FileNotFoundError:
        raise _file_error(path, "no such file") from None
    except IsADirectoryError:
        raise _file_error(path, "is a folder, not a CSV file") from None
    except PermissionError:  # as read_toml has it: the input, not the machine
        raise _file_error(path, "not readable (permission denied)") from None
    except UnicodeDecodeError:
        raise _file_error(path, "not UTF-8 text: not a CSV file") from None
    except csv.Error as err:
        raise _file_error(path, f"not a CSV file: {err}") from None
    if not rows:
        raise _file_error(path, f"empty: expected the header row {','.join(required)}")
    header = [name.strip() for name in rows[0]]
    known = required + optional
    for name in header:
        if name not in known:
            raise _file_error(path, f"header: unknown column '{short(name)[1:-1]}' (columns: {','.join(known)})")
        if header.count(name) > 1:
            raise _file_error(path, f"header: column '{name}' twice")
    for name in required:
        if name not in header:
            raise _file_error(path, f"header: column '{name}' is missing (columns: {','.join(required)}, then "
                                    f"optionally {','.join(optional) or 'none'})")
    columns: dict[str, list] = {name: [] for name in header}
    order = [columns[name] for name in header]
    numeric = [name not in text for name in header]
    for r, row in enumerate(rows[1:], start=1):
        if len(row) != len(header):
            raise _file_error(path, f"row {r}: {len(row)} cells, the header has {len(header)} ({','.join(header)})")
        for c, (cell, values) in enumerate(zip(row, order)):
            if not numeric[c]:
                values.append(cell)
                continue
            try:
                if "_" in cell:
                    raise ValueError  # float() reads 1_000; a CSV writer does not write it
                values.append(float(cell))
            except ValueError:
                raise _file_error(path, f"row {r}: {header[c]} = {short(cell)} is not a number") from None
    return columns, len(rows) - 1


class Sequence(_Sequence):
    """A recording (docs/recordings.md) as visp_active._recording.Sequence holds it, in SI units and
    pixels: ``Sequence.load(folder)`` reads one, ``replay()`` runs it through the controller.

    Made with no arguments it is empty, for a caller to fill (its fields are the C++ struct's)."""

    @classmethod
    def load(cls, folder: str | Path) -> "Sequence":
        """Reads a recording folder: sequence.toml, frames.csv, twists.csv and, when it is there,
        poses.csv. ConfigError (a ValueError) naming the file, the row or key and what is wrong."""
        folder = Path(folder)
        if not folder.is_dir():
            raise ConfigError(f"{folder}: {'no such folder' if not folder.exists() else 'not a folder'}: a "
                              f"recording is a folder of {', '.join(FILES[:3])} (and optionally {FILES[3]})")
        header = _read_header(folder / "sequence.toml")
        scale = header["scale"]
        n = len(header["target.points"])
        seq = cls()
        seq.folder = str(folder)
        for key in ("px", "py", "u0", "v0", "width", "height"):
            setattr(seq, key, header[f"camera.{key}"])
        seq.latency = header["camera.latency"]
        seq.dt = header["control.dt"]
        seq.points = header["target.points"]
        if "desired.pose" in header:
            from ._simulation import Scenario

            sc = Scenario()
            sc.points = seq.points
            try:
                s_star, chi_star = sc.project(header["desired.pose"])
            except ValueError as err:
                raise _file_error(folder / "sequence.toml", f"key 'desired.pose': {err}") from None
            seq.desired_features, seq.desired_depths = s_star, chi_star
        else:
            pixels = header["desired.features"]
            seq.desired_features = np.column_stack([(pixels[:, 0] - seq.u0) / seq.px,
                                                    (pixels[:, 1] - seq.v0) / seq.py]).ravel()
            depths = header["desired.depths"]
            seq.desired_depths = 1 / depths if len(depths) else np.zeros(0)

        t = scale["time"]
        twists, periods = _read_table(folder / "twists.csv", ("stamp",) + TWIST_COLUMNS, ("period",))
        stamps = np.array(twists["stamp"]) * t
        seq.period_stamp = stamps
        if "period" in twists:
            seq.period = np.array(twists["period"]) * t
        else:  # the differences of the stamps; the first period is not used
            seq.period = np.concatenate([[seq.dt], np.diff(stamps)]) if periods else np.zeros(0)
        linear, angular = scale["length"] / t, scale["angle"] / t
        seq.twist = np.column_stack([np.array(twists[c]) * (linear if c[0] == "v" else angular)
                                     for c in TWIST_COLUMNS]).reshape(periods, 6)

        corners = tuple(f"{a}_{i}" for i in range(n) for a in "uv")
        frames_path = folder / "frames.csv"
        frames, count = _read_table(frames_path, ("stamp",), ("arrival", "image") + corners, text=("image",))
        images = "image" in frames
        given = [c for c in corners if c in frames]
        if images and given:
            raise _file_error(frames_path, f"header: an image column and corner columns ({given[0]}): a frame is "
                                           f"one or the other")
        if not images and len(given) < len(corners):
            missing = next(c for c in corners if c not in frames)
            raise _file_error(frames_path, f"header: column '{missing}' is missing: each frame is an image (an image "
                                           f"column) or the pixels u_i, v_i of each of the {n} points")
        seq.frame_stamp = np.array(frames["stamp"]) * t
        seq.frame_arrival = (np.array(frames["arrival"]) * t if "arrival" in frames
                             else seq.frame_stamp + seq.latency)
        if images:
            seq.frame_image = [name.strip() for name in frames["image"]]
        else:
            seq.frame_corners = np.column_stack([frames[c] for c in corners]).reshape(count, 2 * n)
        rate = header["camera.rate"]
        if rate is None:  # not given: from the median interval between the exposures
            gap = float(np.median(np.diff(seq.frame_stamp))) if seq.frame_count > 1 else 0.0
            # under 1.5 dt, a frame at every period (0): a jittering loop's median falls either side of dt
            rate = 1 / gap if gap >= 1.5 * seq.dt else 0.0
        seq.rate = rate

        if (folder / "poses.csv").exists():
            poses, count = _read_table(folder / "poses.csv", ("stamp",) + POSE_COLUMNS)
            seq.pose_stamp = np.array(poses["stamp"]) * t
            seq.pose = np.column_stack([np.array(poses[c]) * (scale["length"] if c[0] == "t" else scale["angle"])
                                        for c in POSE_COLUMNS]).reshape(count, 6)
        try:
            seq.validate()
        except ValueError as err:
            raise ConfigError(f"{folder}/{err}") from None
        return seq

    def replay(self, settings=None, *, case: int = 1) -> "ReplayResult":
        """Runs the sequence through ActiveServo (SequenceReplay, in C++) and returns what it did.

        ``settings``: None (the defaults of data/paper.toml), a ServoSettings (a Scenario is one), or
        a TOML file or dict of data/paper.toml's keys in the sections REPLAY_KEYS (the controller's
        and the detector's; the recording gives the rest, and control.dt). ``case``: the law and
        depth source of the paper's case (1 active, 2 observer, 3 chi*, 4 the truth of poses.csv).
        ConfigError for settings or a sequence the replay cannot take (naming the file and row)."""
        from ._vision import DetectorSettings, SequenceReplay

        if case not in CASES:
            raise ConfigError(f"case must be 1, 2, 3 or 4, got {case!r}")
        servo, detector, window = replay_settings(settings)
        law, depth = CASES[case]
        where = self.folder or "sequence"  # a sequence filled in memory has no folder
        try:
            replay = SequenceReplay(self, servo, law, depth, detector or DetectorSettings(), window)
        except ValueError as err:
            raise ConfigError(f"{where}: {err}") from None
        start = time.perf_counter()
        try:
            log = replay.run()
        except ValueError as err:  # frames.csv row N: ...
            raise ConfigError(f"{where}/{err}") from None
        return ReplayResult(self, replay, log, case, time.perf_counter() - start)


def replay_settings(settings=None) -> tuple[ServoSettings, Any, bool]:
    """(ServoSettings, DetectorSettings or None, search_window) from what Sequence.replay takes;
    ConfigError for a key outside REPLAY_KEYS (the recording's camera, target and dt are its own)."""
    if settings is None:
        return ServoSettings(), None, True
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
    dt, the points and the desired features and depths at poses.desired."""
    h = _Sequence()
    for key in ("px", "py", "u0", "v0", "width", "height"):
        setattr(h, key, getattr(camera, key))
    h.rate, h.latency, h.dt = rate, scenario.camera_latency, scenario.dt
    h.points = scenario.points
    h.desired_features, h.desired_depths = scenario.project(scenario.cdMo)
    return h
