"""Scenario configuration from TOML files (see data/paper.toml for every key).

Units: SI everywhere (metres, radians, seconds) but where a key says otherwise: the rotations of
poses (theta-u in degrees), robot.joints_deg and robot.max_joint_speed_deg, converted here. The
image-mode settings (visp_active._vision) are made only when a run asks for them: a geometric
run never loads ViSP's detection library.
"""
from __future__ import annotations

import math
import os
import sys
import tomllib
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from importlib import resources

from . import _io
from ._core import ActivationCriterion, excitation_mode_from_name, excitation_mode_name
from ._robots import robot_kind_from_name, robot_kind_name
from ._simulation import Scenario

__all__ = ["ConfigError", "Config", "config_items", "read_toml", "load_config", "load_scenario", "scenario_to_toml",
           "pose_from_list", "KEYS", "default_texture"]


class ConfigError(ValueError):
    """A configuration file or value is wrong; the message names the file and the key."""


MAX_MAGNITUDE = 1e15  # no setting is physical beyond this (s, m, 1/s, pixels): larger is a typo or an attack


def parse_number(value: Any) -> float:
    """A finite float of a sane size: integers beyond the float range, subnormal numbers (a rate of
    1e-310) and magnitudes beyond MAX_MAGNITUDE are refused here, naming the value; -0.0 is 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {short(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise ValueError(f"expected a number within the range of a float (about 1.8e308), got an integer of "
                         f"{len(str(abs(value)))} digits") from None
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {value!r}")
    if abs(x) > MAX_MAGNITUDE:
        raise ValueError(f"expected a number of magnitude at most {MAX_MAGNITUDE:g}, got {x:g}")
    if x != 0 and abs(x) < sys.float_info.min:
        raise ValueError(f"{x!r} is a subnormal number (below 2.2e-308): no setting takes such a value")
    return x + 0.0  # -0.0 -> 0.0


def short(value: Any) -> str:
    """repr of a value, cut to 60 characters: a message stays one short line."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def pose_from_list(values: Sequence[float]) -> np.ndarray:
    """4x4 pose from (tx, ty, tz) in metres and theta-u (rx, ry, rz) in degrees."""
    if isinstance(values, (str, bytes)) or len(values) != 6:
        raise ValueError(f"expected [tx, ty, tz, rx, ry, rz] (metres, degrees), got {values!r}")
    return Scenario.pose_from_degrees(*(parse_number(v) for v in values))


def _pose_to_list(M: np.ndarray) -> list[float]:
    return [float(x) for x in Scenario.pose_to_degrees(M)]


MAX_DETECTOR_THREADS = 2**31 - 1  # detector.threads: an int in C++ (DetectorSettings::kMaxThreads bounds it further)
MAX_POINTS = 10_000  # target.points: at most this many (the step is linear in N; validation O(N))


def _points(value: Any) -> np.ndarray:
    if not isinstance(value, list) or not all(isinstance(p, list) and len(p) == 3 for p in value):
        raise ValueError(f"expected a list of [X, Y, Z] points, got {short(value)}")
    if len(value) > MAX_POINTS:
        raise ValueError(f"at most {MAX_POINTS} points, got {len(value)}")
    try:
        return np.array([[parse_number(c) for c in p] for p in value], dtype=float).reshape(len(value), 3)
    except ValueError as err:
        raise ValueError(f"a point's coordinate: {err}") from None


def _boolean(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"expected true or false, got {value!r}")
    return value


def integer(value: Any, low: int, high: int) -> int:
    """The one parser of an integer setting or argument with its bounds (a study's counts, the
    command line's --workers, --repeats, a count key): an int, not a boolean nor a float, from
    ``low`` to ``high`` (the C++ type's range or less); ValueError saying so, the value cut short."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        shown = short(value) if not isinstance(value, int) or abs(value) < 10**30 else f"an integer of {len(str(abs(value)))} digits"
        raise ValueError(f"expected an integer from {low} to {high}, got {shown}")
    return value


def _count(value: Any) -> int:
    return integer(value, 0, 0xFFFFFFFF)  # an unsigned int of the C++ settings


def _counts_upto(high: int) -> Callable[[Any], int]:
    """A count key whose C++ setting is narrower (an int) or whose sane range is: 0 to ``high``."""
    def _count(value: Any) -> int:  # named so: the tables of count keys find it by its name
        return integer(value, 0, high)

    return _count


def _text(value: Any) -> str:
    """A string a TOML file, a message and a file name can hold: UTF-8 (no lone surrogate, as a
    file name in another encoding gives), no NUL."""
    if not isinstance(value, str):
        raise ValueError(f"expected a string, got {short(value)}")
    problem = _io.text_problem(value)
    if problem:
        raise ValueError(f"{problem}, got {short(value)}")
    return value


def _joints(value: Any) -> np.ndarray:
    """Degrees in the file, radians in RobotSettings."""
    if not isinstance(value, list) or len(value) not in (0, 6):
        raise ValueError(f"expected the 6 joint positions in degrees, or [] to solve them from poses.initial, "
                         f"got {value!r}")
    return np.radians(np.array([parse_number(v) for v in value], dtype=float))


def _target(value: Any):
    """[] for the arm's own target, else a pose [tx, ty, tz, rx, ry, rz]."""
    if isinstance(value, list) and not value:
        return None
    return pose_from_list(value)


def _degrees_per_second(value: Any) -> float:
    return math.radians(parse_number(value))


def _displacement(value: Any) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"expected [dx, dy, dz] in metres, got {value!r}")
    return np.array([parse_number(v) for v in value], dtype=float)


def _unless_nan(value: float) -> float | None:
    """None (the key is left out) for NaN, the 'never' of an optional time."""
    return None if math.isnan(value) else float(value)


def _robot_kind(value: Any):
    if not isinstance(value, str):
        raise ValueError(f"expected 'free_camera', 'viper850' or 'afma6', got {short(value)}")
    return robot_kind_from_name(value)


def _excitation(value: Any):
    if not isinstance(value, str):
        raise ValueError(f"expected 'gradient' or 'bounded', got {short(value)}")
    return excitation_mode_from_name(value)


def _activation(value: Any) -> ActivationCriterion.Mode:
    if not isinstance(value, str):
        raise ValueError(f"expected one of 'excitation', 'oracle', 'always', got {value!r}")
    return ActivationCriterion.mode_from_name(value)


# TOML key -> (object, attribute path, parser, writer); object "scenario" is the Scenario,
# "image" the ImageSettings of image mode.
KEYS: dict[str, tuple[str, str, Callable[[Any], Any], Callable[[Any], Any]]] = {
    "target.points": ("scenario", "points", _points, lambda v: np.asarray(v).tolist()),
    "target.texture": ("image", "texture", _text, str),
    "target.displacement": ("scenario", "displacement", _displacement, lambda v: [float(x) for x in v]),
    "target.displacement_time": ("scenario", "displacement_time", parse_number, _unless_nan),
    "poses.desired": ("scenario", "cdMo", pose_from_list, _pose_to_list),
    "poses.initial": ("scenario", "cMo", pose_from_list, _pose_to_list),
    "observer.alpha": ("scenario", "alpha", parse_number, float),
    "observer.d": ("scenario", "d", parse_number, float),
    "observer.chi_hat0": ("scenario", "chi_hat0", parse_number, float),
    "control.kp": ("scenario", "kp", parse_number, float),
    "control.kv": ("scenario", "kv", parse_number, float),
    "control.max_translation_speed": ("scenario", "max_translation_speed", parse_number, float),
    "control.max_rotation_speed": ("scenario", "max_rotation_speed", parse_number, float),
    "active.k": ("scenario", "k", parse_number, float),
    "active.gamma": ("scenario", "gamma", parse_number, float),
    "active.k_sigma": ("scenario", "k_sigma", parse_number, float),
    "active.k_d": ("scenario", "k_d", parse_number, float),
    "active.k_e": ("scenario", "k_e", parse_number, float),
    "active.activation": ("scenario", "activation", _activation, ActivationCriterion.mode_name),
    "active.threshold_on": ("scenario", "threshold_on", parse_number, float),
    "active.threshold_off": ("scenario", "threshold_off", parse_number, float),
    "active.seed": ("scenario", "seed", parse_number, float),
    "active.limit_rate": ("scenario", "limit_rate", parse_number, float),
    "active.orbit_speed": ("scenario", "orbit_speed", parse_number, float),
    "active.excitation": ("scenario", "excitation", _excitation, excitation_mode_name),
    "active.turn_rate": ("scenario", "turn_rate", parse_number, float),
    "active.fov_margin": ("scenario", "fov_margin", parse_number, float),
    "switching.nu_switch": ("scenario", "nu_switch", parse_number, float),
    "switching.align_ratio": ("scenario", "align_ratio", parse_number, float),
    "switching.nu_floor": ("scenario", "nu_floor", parse_number, float),
    "switching.k_align": ("scenario", "k_align", parse_number, float),
    "switching.swirl_limit": ("scenario", "swirl_limit", parse_number, float),
    "switching.align_when_inactive": ("scenario", "align_when_inactive", _boolean, bool),
    "robot.kind": ("scenario", "robot.kind", _robot_kind, robot_kind_name),
    "robot.max_translation_speed": ("scenario", "robot.max_translation_speed", parse_number, float),
    "robot.max_rotation_speed": ("scenario", "robot.max_rotation_speed", parse_number, float),
    "robot.target": ("scenario", "robot.target", _target, lambda v: [] if v is None else _pose_to_list(v)),
    "robot.joints_deg": ("scenario", "robot.joints", _joints, lambda v: [float(x) for x in np.degrees(v)]),
    "robot.max_joint_speed_deg": ("scenario", "robot.max_joint_speed", _degrees_per_second, math.degrees),
    "robot.max_prismatic_speed": ("scenario", "robot.max_prismatic_speed", parse_number, float),
    "tracking.lost_timeout": ("scenario", "lost_timeout", parse_number, float),
    "tracking.startup_timeout": ("scenario", "startup_timeout", parse_number, float),
    "tracking.brake_rate": ("scenario", "brake_rate", parse_number, float),
    "tracking.max_latency": ("scenario", "max_latency", parse_number, float),
    "simulation.dt": ("scenario", "dt", parse_number, float),
    "simulation.duration": ("scenario", "duration", parse_number, float),
    "simulation.record_every": ("scenario", "record_every", _count, int),
    "simulation.early_stop": ("scenario", "early_stop", _boolean, bool),
    "simulation.stop_tolerance": ("scenario", "stop_tolerance", parse_number, float),
    "simulation.stop_speed": ("scenario", "stop_speed", parse_number, float),
    "simulation.stop_hold": ("scenario", "stop_hold", parse_number, float),
    "simulation.converged_tolerance": ("scenario", "converged_tolerance", parse_number, float),
    "simulation.period_jitter": ("scenario", "period_jitter", parse_number, float),
    "simulation.seed": ("scenario", "simulation_seed", _count, int),
    "limits.max_speed": ("scenario", "divergence_speed", parse_number, float),
    "limits.max_rotation_speed": ("scenario", "divergence_rotation_speed", parse_number, float),
    "limits.max_inverse_depth": ("scenario", "max_inverse_depth", parse_number, float),
    "camera.width": ("scenario", "camera.width", _count, int),
    "camera.height": ("scenario", "camera.height", _count, int),
    "camera.px": ("scenario", "camera.px", parse_number, float),
    "camera.py": ("scenario", "camera.py", parse_number, float),
    "camera.u0": ("scenario", "camera.u0", parse_number, float),
    "camera.v0": ("scenario", "camera.v0", parse_number, float),
    "camera.rate": ("image", "rate", parse_number, float),
    "camera.latency": ("scenario", "camera_latency", parse_number, float),
    "camera.geometric_rate": ("scenario", "geometric_rate", parse_number, float),
    "faults.noise_sigma": ("image", "faults.noise_sigma", parse_number, float),
    "faults.blur_sigma": ("image", "faults.blur_sigma", parse_number, float),
    "faults.drop_rate": ("image", "drop_rate", parse_number, float),
    "faults.seed": ("image", "faults.seed", _count, int),
    "detector.decimation": ("image", "detector.decimation", parse_number, float),
    "detector.threads": ("image", "detector.threads", _counts_upto(MAX_DETECTOR_THREADS), int),
    "detector.search_window": ("image", "search_window", _boolean, bool),
}
# the keys only a geometric run reads (the "image" keys of KEYS only an image run reads)
GEOMETRIC_ONLY = ("camera.geometric_rate",)


def default_texture() -> str:
    """The AprilTag 36h11 id 0 texture shipped with the package (data/tag36h11_0.png)."""
    return str(resources.files("visp_active") / "data" / "tag36h11_0.png")


# Keys of visp-active 0.1 whose unit is now in their name: a file that still has them is refused.
RENAMED = {"robot.joints": "robot.joints_deg", "robot.max_joint_speed": "robot.max_joint_speed_deg"}


def image_settings():
    """Default ImageSettings (visp_active._vision, loaded here: image mode only)."""
    from ._vision import ImageSettings

    image = ImageSettings()
    image.texture = default_texture()
    return image


class Config:
    """A scenario and the image-mode settings, as read from one TOML file.

    ``image`` (ImageSettings) is made and checked when first asked for: the image-mode keys of a
    file are kept until then, so that a geometric run never loads the vision module.
    """

    def __init__(self, scenario: Scenario, image=None, source: str = "defaults"):
        self.scenario = scenario
        self.source = source
        self._image = image
        self._image_keys: dict[str, Any] = {}  # image-mode key -> its parsed value, set when image is made
        self.given: list[str] = []  # the keys the file or dict gave, in its order

    def unused(self, mode: str) -> list[str]:
        """The keys given that a run in ``mode`` does not read: the image-mode keys in geometric
        mode, camera.geometric_rate in image mode."""
        if mode == "geometric":
            return [k for k in self.given if KEYS[k][0] == "image"]
        return [k for k in self.given if k in GEOMETRIC_ONLY]

    @property
    def image(self):
        if self._image is None:
            image = image_settings()
            for key, value in self._image_keys.items():
                target, name = _path(image, KEYS[key][1])
                setattr(target, name, value)
            try:
                image.validate(self.scenario.camera)
            except ValueError as err:
                raise ConfigError(f"{self.source}: {err}") from None
            if image.rate * self.scenario.dt > 1 + 1e-9:
                raise ConfigError(f"{self.source}: camera.rate = {image.rate:g} /s is faster than the control loop "
                                  f"(1 / simulation.dt = {1 / self.scenario.dt:g} /s): a frame is read at a control "
                                  f"step")
            self._image = image
        return self._image

    @image.setter
    def image(self, image) -> None:
        self._image = image


def _path(target: Any, path: str):
    *parents, name = path.split(".")
    for parent in parents:
        target = getattr(target, parent)
    return target, name


def _owner(config: Config, obj: str, path: str):
    return _path(config.scenario if obj == "scenario" else config.image, path)


MAX_FILE_BYTES = 16 << 20  # a configuration or spec file larger than this is not one


def read_toml(path: str | Path, source: str | None = None) -> dict:
    """The table of a TOML file; ConfigError naming the file when it cannot be read or parsed: not
    a regular file (a folder, /dev/zero, a pipe), larger than 16 MB, nested too deeply."""
    import stat

    source = source or str(path)
    try:
        mode = os.stat(path).st_mode  # before opening: a pipe would block open() until a writer comes
        if stat.S_ISDIR(mode):
            raise IsADirectoryError(path)
        if not stat.S_ISREG(mode):
            raise ConfigError(f"{source}: not a regular file (a device, a pipe or a socket)")
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise ConfigError(f"{source}: larger than {MAX_FILE_BYTES >> 20} MB: not a configuration file")
        return tomllib.loads(data.decode("utf-8"))
    except RecursionError:
        raise ConfigError(f"{source}: not valid TOML: nested too deeply") from None
    except FileNotFoundError:
        raise ConfigError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{source}: is a folder, not a TOML file") from None
    except PermissionError:
        raise ConfigError(f"{source}: not readable (permission denied)") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{source}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{source}: not valid TOML: {err}") from None
    except OSError as err:
        raise ConfigError(f"{source}: cannot be read: {err.strerror}") from None


def flatten_table(table: dict, source: str) -> dict[str, Any]:
    """{"control": {"kp": 2}} or {"control.kp": 2} -> {"control.kp": 2}. A key given in both
    spellings is refused, naming both: one setting is said once."""
    flat, spelled = {}, {}

    def put(key, value, spelling):
        if key in flat:
            raise ConfigError(f"{source}: key '{key}' is given twice, as {spelled[key]} and as {spelling}: keep one")
        flat[key], spelled[key] = value, spelling

    for section, body in table.items():
        if not isinstance(section, str):
            raise ConfigError(f"{source}: key {section!r}: keys are strings")
        if "." in section:
            put(section, body, f"\"{section}\"")
            continue
        if not isinstance(body, dict):
            raise ConfigError(f"{source}: key '{section}': expected a [{section}] table, got a value")
        for key, value in body.items():
            put(f"{section}.{key}", value, f"{key} in [{section}]")
    return flat


def load_config(path: str | Path | dict | None = None, *, initial_pose: Sequence[float] | None = None,
                camera_rate: float | None = None, robot: str | None = None, source: str | None = None,
                mode: str | None = None) -> Config:
    """The default scenario and image settings, overridden by the keys of ``path``, then by
    ``initial_pose``, ``camera_rate`` and ``robot`` (robot.kind).

    ``mode``: "image" checks the image-mode settings now, "geometric" leaves them unmade (a
    geometric run does not need them), None checks them now when ``path`` or ``camera_rate`` sets one.
    ``camera_rate`` is the mode's frame rate: camera.geometric_rate in geometric mode, camera.rate
    otherwise. ``Config.unused(mode)`` lists the keys of ``path`` that the mode does not read.

    ``path`` is a TOML file, or a dict of the same keys: as a TOML table ({"control": {"kp": 2}})
    or dotted ({"control.kp": 2}); ``source`` names it in messages (default "dict").
    Raises ConfigError naming the file and key for unknown keys, wrong types or out-of-range values.
    """
    table = None
    if isinstance(path, dict):
        source, table = source or "dict", path
    elif path is not None:
        source = source or str(path)
        table = read_toml(path, source)
    source = source or "defaults"
    config = Config(Scenario(), source=source)
    if table is not None:
        for key, value in flatten_table(table, source).items():
            if key in RENAMED:
                raise ConfigError(f"{source}: key '{key}' is now '{RENAMED[key]}' (visp-active 0.2 names the unit)")
            if key not in KEYS:
                raise ConfigError(f"{source}: unknown key '{key}' (known: {', '.join(KEYS)})")
            obj, attribute, parse, _ = KEYS[key]
            config.given.append(key)
            try:
                if obj == "image":
                    config._image_keys[key] = parse(value)
                else:
                    target, name = _owner(config, obj, attribute)
                    setattr(target, name, parse(value))
            except (ValueError, TypeError) as err:
                raise ConfigError(f"{source}: key '{key}': {err}") from None
    if initial_pose is not None:
        try:
            config.scenario.cMo = pose_from_list(initial_pose)
        except (ValueError, TypeError) as err:
            raise ConfigError(f"--initial-pose: {err}") from None
    if camera_rate is not None:  # the mode's rate: image mode's camera.rate, geometric mode's geometric_rate
        key = "camera.geometric_rate" if mode == "geometric" else "camera.rate"
        try:
            rate = parse_number(camera_rate)  # the one parser of numbers: NaN, 5e-324, 1e308 refused
        except ValueError as err:
            raise ConfigError(f"--camera-rate: frames per second ({key}): {err}") from None
        if rate <= 0:
            raise ConfigError(f"--camera-rate: {key} must be positive (frames per second), got {rate:g}")
        if rate * config.scenario.dt > 1 + 1e-9:
            raise ConfigError(f"--camera-rate: {key} = {rate:g} /s is faster than the control loop "
                              f"(1 / simulation.dt = {1 / config.scenario.dt:g} /s)")
        if mode == "geometric":
            config.scenario.geometric_rate = rate
        else:
            config._image_keys["camera.rate"] = rate
    if robot is not None:
        try:
            config.scenario.robot.kind = _robot_kind(robot)
        except ValueError as err:
            raise ConfigError(f"--robot: {err}") from None
    try:
        config.scenario.validate()
    except ValueError as err:
        raise ConfigError(f"{source}: {err}") from None
    if mode == "image" or (mode is None and config._image_keys):
        config.image  # noqa: B018  (made and checked: ConfigError naming the key)
    return config


def load_scenario(path: str | Path | None = None, *, initial_pose: Sequence[float] | None = None) -> Scenario:
    """The scenario part of load_config()."""
    return load_config(path, initial_pose=initial_pose).scenario


def _toml_string(text: str) -> str:
    """A TOML basic string that reads back as ``text``: the quote, the backslash and the control
    characters escaped (a texture named 'q"uote.png' cannot end the string or break the file)."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def config_items(scenario: Scenario, image=None) -> dict[str, Any]:
    """Every setting as {dotted key: value} in TOML types, the form load_config reads back (image-mode
    keys only when ``image``, an ImageSettings, is given; an optional time that is unset is left out)."""
    config = Config(scenario, image)
    items = {}
    for key, (obj, attribute, _, write) in KEYS.items():
        if obj == "image" and image is None:
            continue
        target, attr = _owner(config, obj, attribute)
        value = write(getattr(target, attr))
        if value is not None:
            items[key] = value
    return items


def scenario_to_toml(scenario: Scenario, image=None) -> str:
    """The settings as a TOML document that load_config reads back to the same values
    (image-mode keys only when ``image`` is given)."""
    lines, section = [], None
    for key, value in config_items(scenario, image).items():
        sec, name = key.split(".")
        if sec != section:
            lines.append(f"\n[{sec}]" if lines else f"[{sec}]")
            section = sec
        lines.append(f"{name} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"
