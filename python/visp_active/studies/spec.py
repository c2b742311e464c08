"""A study's spec: its tables validated before anything runs, the scenario draws, and which
value of a list or a grid a recorded parameter is."""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..config import KEYS, ConfigError, integer, load_config, parse_number, read_toml, short
from ..experiment import MODES, check_image_mode
from ..results import CASE_NAMES

__all__ = ["StudySpec", "chooser", "in_box", "spec_from_canonical"]

STUDY_KEYS = {"scenarios", "seed", "mode", "cases", "series", "series_every", "early_stop", "max_scenarios"}
MAX_SCENARIOS = 1_000_000  # study.max_scenarios' default: a study's size (draws times the grid) at most this
TABLES = {"study", "base", "vary"}


@dataclass(frozen=True)
class StudySpec:
    """A validated study spec; ``parameters(i)`` gives scenario i's settings."""

    scenarios: int
    seed: int
    mode: str
    cases: tuple[int, ...]
    base: dict[str, Any]
    vary: dict[str, dict]
    series: tuple[int, ...] = ()   #: scenarios whose time series are kept (every ``series_every`` steps)
    series_every: int = 10
    early_stop: bool = True        #: runs end once converged (simulation.early_stop)
    source: str = field(default="dict", compare=False)
    max_scenarios: int = MAX_SCENARIOS  #: study.max_scenarios: the largest size allowed

    @classmethod
    def from_file(cls, path: str | Path) -> "StudySpec":
        return cls.from_dict(read_toml(path), str(path))

    @classmethod
    def from_dict(cls, table: dict, source: str = "dict") -> "StudySpec":
        """Validates everything before anything runs; ConfigError names the source, the key and the reason."""
        def fail(key, reason):
            raise ConfigError(f"{source}: key '{key}': {reason}")

        if not isinstance(table, dict):
            raise ConfigError(f"{source}: a study spec is a table with [study], [base] and [vary]")
        for name in table:
            if name not in TABLES:
                fail(name, f"unknown table (known: {', '.join(sorted(TABLES))})")
            if not isinstance(table[name], dict):
                fail(name, f"expected a [{name}] table")
        study = table.get("study", {})
        for key in study:
            if key not in STUDY_KEYS:
                fail(f"study.{key}", f"unknown key (known: {', '.join(sorted(STUDY_KEYS))})")
        def whole(key, default, low, high):
            try:
                return integer(study.get(key, default), low, high)
            except ValueError as err:
                fail(f"study.{key}", str(err))

        # each with its bounds: a seed numpy takes, series_every a C++ unsigned int (record_every)
        scenarios, seed = whole("scenarios", 1, 1, 2**63 - 1), whole("seed", 0, 0, 2**63 - 1)
        series_every = whole("series_every", 10, 1, 0xFFFFFFFF)
        largest = whole("max_scenarios", MAX_SCENARIOS, 1, 2**63 - 1)
        mode = study.get("mode", "geometric")
        if mode not in MODES:
            fail("study.mode", f"expected one of {', '.join(MODES)}, got {mode!r}")
        cases = study.get("cases", [1, 2, 3, 4])
        if (not isinstance(cases, list) or not cases
                or any(isinstance(c, bool) or not isinstance(c, int) or c not in CASE_NAMES for c in cases)
                or len(set(cases)) != len(cases)):
            fail("study.cases", f"expected distinct cases among 1, 2, 3, 4, got {cases!r}")
        early_stop = study.get("early_stop", True)
        if not isinstance(early_stop, bool):
            fail("study.early_stop", f"expected true or false, got {early_stop!r}")
        base, vary = dict(table.get("base", {})), dict(table.get("vary", {}))
        for key in list(base) + list(vary):
            if key not in KEYS:
                fail(key, "not a key of data/paper.toml (dotted, e.g. \"control.kp\")")
        for key in set(base) & set(vary):
            fail(key, "given in both [base] and [vary]")
        for key, dist in vary.items():
            vary[key] = _check_distribution(key, dist, fail)
        series = study.get("series", [])
        if not isinstance(series, list):
            fail("study.series", f"expected a list of scenario indices, got {series!r}")
        grid = math.prod(len(d["grid"]) for d in vary.values() if "grid" in d)
        if scenarios * grid > largest:
            fail("study.scenarios", f"{scenarios} draws times {grid} grid combinations = {scenarios * grid} scenarios, "
                                    f"beyond study.max_scenarios = {largest}; raise it if you mean it")
        spec = cls(scenarios, seed, mode, tuple(cases), base, vary, (), series_every, early_stop, source, largest)
        for i in series:
            if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < spec.total:
                fail("study.series", f"{i!r} is not a scenario index (0 to {spec.total - 1})")
        spec = cls(scenarios, seed, mode, tuple(cases), base, vary, tuple(sorted(set(series))), series_every,
                   early_stop, source, largest)
        _check_every_value(spec, source)
        return spec

    @property
    def grid(self) -> list[tuple[str, list]]:
        """The grid axes: (key, values), in key order."""
        return [(k, d["grid"]) for k, d in sorted(self.vary.items()) if "grid" in d]

    @property
    def total(self) -> int:
        """Number of scenarios: the draws times the grid combinations."""
        return self.scenarios * math.prod(len(v) for _, v in self.grid)

    def canonical(self) -> dict:
        """The spec as plain data, keys sorted: what the hash and study.json are made of."""
        study = {"scenarios": self.scenarios, "seed": self.seed, "mode": self.mode, "cases": list(self.cases),
                 "series": list(self.series), "series_every": self.series_every, "early_stop": self.early_stop}
        if self.max_scenarios != MAX_SCENARIOS:
            study["max_scenarios"] = self.max_scenarios
        return {"study": study,
                "base": dict(sorted(self.base.items())), "vary": dict(sorted(self.vary.items()))}

    def hash(self) -> str:
        return hashlib.sha256(json.dumps(self.canonical(), sort_keys=True).encode()).hexdigest()

    def parameters(self, index: int) -> dict[str, Any]:
        """Scenario ``index``'s settings that the study sets: [base], the draws and the grid values."""
        if not 0 <= index < self.total:
            raise IndexError(f"scenario {index} out of range (0 to {self.total - 1})")
        combos = math.prod(len(v) for _, v in self.grid)
        draw, combo = divmod(index, combos)
        rng = np.random.default_rng([self.seed, draw])
        params = dict(self.base)
        for key, dist in sorted(self.vary.items()):
            if "low" in dist:
                low, high = np.asarray(dist["low"], float), np.asarray(dist["high"], float)
                value = np.asarray(rng.uniform(low, high))  # a float for a scalar box
                params[key] = value.tolist() if value.ndim else float(value)
            elif "values" in dist:
                params[key] = dist["values"][int(rng.integers(len(dist["values"])))]
        for key, values in reversed(self.grid):
            combo, j = divmod(combo, len(values))
            params[key] = values[j]
        return params

    def config(self, index: int):
        """Scenario ``index`` as a Config, with the study's recording and early-stop settings."""
        recording = {"simulation.record_every": self.series_every if index in self.series else 0}
        config = load_config({**self.parameters(index), **recording}, source=f"{self.source}: scenario {index}",
                             mode=self.mode)  # validated with the recording it runs with (the series' memory)
        config.scenario.early_stop = self.early_stop
        return config


def _sample(dist: dict):
    """A value the distribution can take, to check it against its key."""
    if "low" in dist:
        return dist["low"]
    return (dist.get("values") or dist.get("grid"))[0]


def _candidates(dist: dict) -> list:
    """Every value of a list or a grid; both corners and the middle of a box."""
    if "low" in dist:
        low, high = dist["low"], dist["high"]
        middle = [(a + b) / 2 for a, b in zip(low, high)] if isinstance(low, list) else (low + high) / 2
        return [low, high, middle]
    return list(dist.get("values") or dist.get("grid"))


def _check_every_value(spec: "StudySpec", source: str) -> None:
    """Every value a spec can produce for a key, the other keys at their first, validated as a
    scenario (and in image mode as the tag's view) before the study's folder is touched:
    ConfigError naming the key and the value."""
    first = {k: _sample(d) for k, d in spec.vary.items()}
    # the recording a scenario runs with (StudySpec.config): series_every for those of study.series, else none
    recording = {"simulation.record_every": spec.series_every if spec.series else 0}
    base = {**spec.base, **recording}
    checked = [{**base, **first}]
    for key, dist in sorted(spec.vary.items()):
        checked += [{**base, **first, key: value} for value in _candidates(dist)[1:]]
    for table in checked:
        differing = {k: v for k, v in table.items() if k in spec.vary and v != first[k]}
        label = ", ".join(f"{k} = {short(v)}" for k, v in differing.items()) or "the first values"
        if spec.series:
            label += f"; the scenarios of study.series kept every study.series_every = {spec.series_every} steps"
        try:
            config = load_config(table, source=f"{source} ({label})", mode=spec.mode)
            if spec.mode == "image":
                check_image_mode(config.scenario, config.image)
        except ConfigError:
            raise
        except ValueError as err:
            raise ConfigError(f"{source} ({label}): {err}") from None


def _check_distribution(key: str, dist: Any, fail: Callable) -> dict:
    forms = "{ low = ..., high = ... }, { values = [...] } or { grid = [...] }"
    if not isinstance(dist, dict):
        fail(key, f"expected a distribution {forms}, got {dist!r}")
    if set(dist) == {"low", "high"}:
        low, high = dist["low"], dist["high"]
        if isinstance(low, list) != isinstance(high, list) or (isinstance(low, list) and len(low) != len(high)):
            fail(key, f"low and high must have the same length, got {short(low)} and {short(high)}")
        lows, highs = (low, high) if isinstance(low, list) else ([low], [high])
        for v in lows + highs:
            try:
                parse_number(v)  # the one parser of numbers: 10**400, NaN, subnormals and 1e16 refused
            except ValueError as err:
                fail(key, f"low and high must be numbers: {err}")
        if any(a > b for a, b in zip(lows, highs)):
            fail(key, f"low must not exceed high, got {short(low)} and {short(high)}")
        for bound in (low, high):
            _check_value(key, bound, fail)
        return {"low": low, "high": high}
    for form in ("values", "grid"):
        if set(dist) == {form}:
            values = dist[form]
            if not isinstance(values, list) or not values:
                fail(key, f"{form} must be a non-empty list, got {values!r}")
            for v in values:
                _check_value(key, v, fail)
            return {form: values}
    fail(key, f"expected a distribution {forms}, got {dist!r}")


def _check_value(key: str, value: Any, fail: Callable) -> None:
    try:
        KEYS[key][2](value)
    except (ValueError, TypeError) as err:
        fail(key, f"{short(value)}: {err}")


@lru_cache(maxsize=4)
def spec_from_canonical(text: str) -> StudySpec:
    return StudySpec.from_dict(json.loads(text), "study")


def _numeric(value) -> bool:
    """A number (not a boolean) or a list of them, nested: what a box or a vector value holds."""
    if isinstance(value, list):
        return all(_numeric(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _close(a, b) -> bool:
    """Whether a recorded parameter is the spec's value (a number, a vector, a list of points, a
    text), to the precision of the degrees-radians round trip of poses."""
    if not (_numeric(a) and _numeric(b)):
        return a == b and type(a) is type(b)
    try:
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return False
    return x.shape == y.shape and bool(np.all(np.isfinite(x))) and bool(np.allclose(x, y, rtol=1e-9, atol=1e-9))


def _exact(value) -> str:
    """A value's text for an exact lookup: numbers as floats (1 and 1.0 are one value)."""
    def norm(v):
        if isinstance(v, list):
            return [norm(x) for x in v]
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            try:
                return float(v)
            except OverflowError:
                return str(v)
        return v

    return json.dumps(norm(value))


def chooser(dist: dict) -> Callable[[Any], int | None]:
    """Which value of a list or a grid a recorded parameter is (None: none of them): an exact
    lookup first (O(1)), then the values within the precision of the degrees-radians round trip
    of poses, so that reading N records of a list of V values is O(N) for numbers and texts."""
    values = dist.get("values") or dist.get("grid")
    exact: dict[str, int] = {}
    for j, v in enumerate(values):
        exact.setdefault(_exact(v), j)
    def choose(value):
        j = exact.get(_exact(value))
        if j is not None or isinstance(value, (str, bool)) or not isinstance(value, (list, int, float)):
            return j
        return next((j for j, v in enumerate(values) if _close(value, v)), None)

    return choose


def in_box(value, dist: dict) -> bool:
    low, high = dist["low"], dist["high"]
    if not _numeric(value):
        return False
    try:
        x, lo, hi = (np.asarray(v, dtype=float) for v in (value, low, high))
    except (TypeError, ValueError, OverflowError):
        return False
    slack = 1e-9 * np.maximum(1.0, np.abs(hi - lo))
    return x.shape == lo.shape and bool(np.all(np.isfinite(x))) and bool(np.all((x >= lo - slack) & (x <= hi + slack)))
