"""Scenario configuration from TOML files (see data/paper.toml for every key)."""
from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ._core import ActivationCriterion, Scenario

__all__ = ["ConfigError", "load_scenario", "scenario_to_toml", "pose_from_list", "KEYS"]


class ConfigError(ValueError):
    """A configuration file or value is wrong; the message names the file and the key."""


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value!r}")
    return float(value)


def pose_from_list(values: Sequence[float]) -> np.ndarray:
    """4x4 pose from (tx, ty, tz) in metres and theta-u (rx, ry, rz) in degrees."""
    if isinstance(values, (str, bytes)) or len(values) != 6:
        raise ValueError(f"expected [tx, ty, tz, rx, ry, rz] (metres, degrees), got {values!r}")
    return Scenario.pose_from_degrees(*(_number(v) for v in values))


def _pose_to_list(M: np.ndarray) -> list[float]:
    return [float(x) for x in Scenario.pose_to_degrees(M)]


def _points(value: Any) -> np.ndarray:
    pts = np.asarray(value, dtype=float) if isinstance(value, list) else None
    if pts is None or pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"expected a list of [X, Y, Z] points, got {value!r}")
    return pts


def _boolean(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"expected true or false, got {value!r}")
    return value


def _activation(value: Any) -> ActivationCriterion.Mode:
    if not isinstance(value, str):
        raise ValueError(f"expected one of 'excitation', 'oracle', 'always', got {value!r}")
    return ActivationCriterion.mode_from_name(value)


# TOML key -> (Scenario attribute, parser, writer)
KEYS: dict[str, tuple[str, Callable[[Any], Any], Callable[[Any], Any]]] = {
    "target.points": ("points", _points, lambda v: np.asarray(v).tolist()),
    "poses.desired": ("cdMo", pose_from_list, _pose_to_list),
    "poses.initial": ("cMo", pose_from_list, _pose_to_list),
    "observer.alpha": ("alpha", _number, float),
    "observer.d": ("d", _number, float),
    "observer.chi_hat0": ("chi_hat0", _number, float),
    "control.kp": ("kp", _number, float),
    "control.kv": ("kv", _number, float),
    "active.k": ("k", _number, float),
    "active.gamma": ("gamma", _number, float),
    "active.k_sigma": ("k_sigma", _number, float),
    "active.k_d": ("k_d", _number, float),
    "active.activation": ("activation", _activation, ActivationCriterion.mode_name),
    "active.threshold": ("activation_threshold", _number, float),
    "switching.nu_switch": ("nu_switch", _number, float),
    "switching.align_ratio": ("align_ratio", _number, float),
    "switching.nu_floor": ("nu_floor", _number, float),
    "switching.k_align": ("k_align", _number, float),
    "switching.align_when_inactive": ("align_when_inactive", _boolean, bool),
    "simulation.dt": ("dt", _number, float),
    "simulation.duration": ("duration", _number, float),
}


def _flatten(table: dict, source: str) -> dict[str, Any]:
    flat = {}
    for section, body in table.items():
        if not isinstance(body, dict):
            raise ConfigError(f"{source}: key '{section}': expected a [{section}] table, got a value")
        for key, value in body.items():
            flat[f"{section}.{key}"] = value
    return flat


def load_scenario(path: str | Path | None = None, *, initial_pose: Sequence[float] | None = None) -> Scenario:
    """The paper's scenario, overridden by the keys of the TOML file at ``path`` and by ``initial_pose``.

    Raises ConfigError naming the file and key for unknown keys, wrong types or out-of-range values.
    """
    scenario = Scenario()
    source = "defaults"
    if path is not None:
        source = str(path)
        try:
            with open(path, "rb") as f:
                table = tomllib.load(f)
        except FileNotFoundError:
            raise ConfigError(f"{source}: no such file") from None
        except tomllib.TOMLDecodeError as err:
            raise ConfigError(f"{source}: not valid TOML: {err}") from None
        for key, value in _flatten(table, source).items():
            if key not in KEYS:
                raise ConfigError(f"{source}: unknown key '{key}' (known: {', '.join(KEYS)})")
            attribute, parse, _ = KEYS[key]
            try:
                setattr(scenario, attribute, parse(value))
            except (ValueError, TypeError) as err:
                raise ConfigError(f"{source}: key '{key}': {err}") from None
    if initial_pose is not None:
        try:
            scenario.cMo = pose_from_list(initial_pose)
        except (ValueError, TypeError) as err:
            raise ConfigError(f"--initial-pose: {err}") from None
    try:
        scenario.validate()
    except ValueError as err:
        raise ConfigError(f"{source}: {err}") from None
    return scenario


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def scenario_to_toml(scenario: Scenario) -> str:
    """The scenario as a TOML document that load_scenario reads back to the same values."""
    lines, section = [], None
    for key, (attribute, _, write) in KEYS.items():
        sec, name = key.split(".")
        if sec != section:
            lines.append(f"\n[{sec}]" if lines else f"[{sec}]")
            section = sec
        lines.append(f"{name} = {_toml_value(write(getattr(scenario, attribute)))}")
    return "\n".join(lines) + "\n"
