"""Studies over populations of scenarios: a spec, a parallel and resumable batch, a results table.

A study spec (TOML, or the same as a dict) draws scenarios around data/paper.toml::

    [study]
    scenarios = 1000          # random draws
    seed = 7
    mode = "geometric"        # or "image"
    cases = [1, 2, 3, 4]
    [base]                    # any key of data/paper.toml, dotted, for every scenario
    "simulation.duration" = 12.0
    [vary]                    # a distribution over any key of data/paper.toml
    "poses.initial" = { low = [-0.05, -0.05, 0.55, -20, -20, -45], high = [0.05, 0.05, 0.8, 20, 20, 45] }
    "observer.chi_hat0" = { values = [0.5, 1.0, 2.0] }    # uniform choice
    "faults.noise_sigma" = { grid = [0.0, 0.5, 1.0] }     # a grid axis, crossed with the draws

The study has ``scenarios`` times the product of the grid lengths scenarios. Scenario i is draw
i // G of the grid combination i % G (G the number of combinations); the draw's random values come
from numpy's generator seeded with (seed, draw), so any scenario can be run again alone.

>>> study = Study.from_spec("data/batch-example.toml").run(workers=2)
>>> study.results          # pandas DataFrame, one row per scenario and case
>>> study.plot_summary("summary.png", by="observer.chi_hat0")

The summary (summary.json, the figures, report.html, the claims over a study) is visp_active.summary.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib.machinery
import itertools
import json
import math
import multiprocessing.context
import os
import signal
import statistics
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from functools import lru_cache
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from . import _io
from ._errors import _ENVIRONMENT_ERRNOS
from ._progress import ProgressBar
from .config import KEYS, ConfigError, _number, config_items, integer, load_config, read_toml
from .experiment import MODES, PaperExperiment
from .results import CASE_NAMES
from .sweep import CONVERGED_TOLERANCE as STRICT_TOLERANCE

__all__ = ["Study", "StudySpec", "failed_record", "results_frame", "run_scenario"]

STUDY_KEYS = {"scenarios", "seed", "mode", "cases", "series", "series_every", "early_stop", "max_scenarios"}
MAX_SCENARIOS = 1_000_000  # study.max_scenarios' default: a study's size (draws times the grid) at most this
TABLES = {"study", "base", "vary"}
METRICS = ("t_nu_1pct", "t_z_10pct", "nu_final_rel", "z_final")
# "converged" means one thing in every output: nu_final <= simulation.converged_tolerance nu0, the
# record's own flag. The paper's stricter figure is a field of its own name.
STRICT = "reached_1e-4"  # nu_final <= STRICT_TOLERANCE nu0: the claims' own threshold (visp_active.sweep)


def _json_safe(obj):
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return None if not math.isfinite(obj) else float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.ndarray):
        return _json_safe(obj.tolist())
    return obj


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
        label = ", ".join(f"{k} = {_short(v)}" for k, v in differing.items()) or "the first values"
        if spec.series:
            label += f"; the scenarios of study.series kept every study.series_every = {spec.series_every} steps"
        try:
            config = load_config(table, source=f"{source} ({label})", mode=spec.mode)
            if spec.mode == "image":
                from .experiment import _check_image_mode

                _check_image_mode(config.scenario, config.image)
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
            fail(key, f"low and high must have the same length, got {_short(low)} and {_short(high)}")
        lows, highs = (low, high) if isinstance(low, list) else ([low], [high])
        for v in lows + highs:
            try:
                _number(v)  # the one parser of numbers: 10**400, NaN, subnormals and 1e16 refused
            except ValueError as err:
                fail(key, f"low and high must be numbers: {err}")
        if any(a > b for a, b in zip(lows, highs)):
            fail(key, f"low must not exceed high, got {_short(low)} and {_short(high)}")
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
        fail(key, f"{_short(value)}: {err}")


@lru_cache(maxsize=4)
def _spec_from_canonical(text: str) -> StudySpec:
    return StudySpec.from_dict(json.loads(text), "study")


def run_scenario(spec: str | dict, index: int) -> dict:
    """Runs scenario ``index`` of a study (its canonical spec as JSON text or dict): the record of
    runs.jsonl, {"scenario" (the index), "spec", "parameters" (every setting), "cases": {case: metrics}}, and, for the
    scenarios of study.series, "series": {case: {name: list}} every series_every steps.

    Deterministic: the same spec and index give the same record, on any machine running this build.
    """
    spec = _spec_from_canonical(spec if isinstance(spec, str) else json.dumps(spec, sort_keys=True))
    try:
        config = spec.config(index)
    except ConfigError as err:  # a draw inside a box the checks of its corners did not foresee
        return failed_record(spec, index, "invalid", str(err))
    image = config.image if spec.mode == "image" else None
    exp = PaperExperiment(config.scenario, mode=spec.mode, image=image)
    exp.run(cases=spec.cases, progress=False, threads=1)
    record = {"scenario": index, "spec": spec.hash()[:16], "parameters": config_items(config.scenario, image),
              "cases": {str(c): r.metrics() for c, r in sorted(exp.results.items())}}
    if index in spec.series:
        record["series"] = {str(c): {"t": r.t, "nu": r.nu, "z_norm": r.z_norm, "phase": r.phase, "u": r.u}
                            for c, r in exp.results.items()}
    return _json_safe(record)


def failed_record(spec: StudySpec, index: int, status: str, message: str) -> dict:
    """The record of scenario ``index`` when its cases could not run: every case with ``status``
    and ``message``, its metrics null, not converged (nor monotone); the parameters the spec gives it."""
    cases = {str(c): {**dict.fromkeys(RECORD_FIELDS), "name": CASE_NAMES[c], "status": status, "message": message,
                      "converged": False, "nu_monotone_after_norm": False} for c in spec.cases}
    return _json_safe({"scenario": index, "spec": spec.hash()[:16], "parameters": spec.parameters(index),
                       "cases": cases})


RECORD_FIELDS = ("status", "message", "nu0", "nu_final", "t_nu_1pct", "z0", "z_final", "t_z_10pct", "converged")
RECORD_KEYS = {"scenario", "spec", "parameters", "cases"}  # a journal line's keys (series go to series/)
# The scenario's field was "index" in the journals of visp-active 0.2 up to issue 18; those still read.
LEGACY_SCENARIO = "index"
MAX_MESSAGE = 4096  # a case's message, in characters: the C++ messages are one line


def _real(low: float | None = None, optional: bool = True) -> Callable[[Any], bool]:
    """A metric field that is a JSON number (not a boolean), finite, within a float's range (an
    integer of 400 digits is not), at least ``low``; or null when ``optional``."""
    def check(value):
        if value is None:
            return optional
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        try:
            x = float(value)
        except OverflowError:
            return False
        return math.isfinite(x) and (low is None or x >= low)

    return check


def _whole(low: int, high: int, optional: bool = False) -> Callable[[Any], bool]:
    return lambda v: (optional and v is None) or (not isinstance(v, bool) and isinstance(v, int) and low <= v <= high)


_flag = lambda v: isinstance(v, bool)  # noqa: E731
_word = lambda v: isinstance(v, str) and 0 < len(v) <= 64 and v.replace("_", "").isalnum() and v.isascii()  # noqa: E731
# every field a case's metrics may have, with its type and bounds (RECORD_FIELDS and name required)
METRIC_FIELDS: dict[str, Callable[[Any], bool]] = {
    "name": _word, "status": _word, "message": lambda v: isinstance(v, str) and len(v) <= MAX_MESSAGE,
    "converged": _flag, "early_stop": _flag, "alignment_forced": _flag, "nu_monotone_after_norm": _flag,
    **{k: _real(0.0) for k in ("nu0", "nu_final", "nu_true_final", "z0", "z_final", "z_3s", "v_max", "w_max",
                               "t_nu_1pct", "t_z_10pct", "t_z_20pct", "t_switch", "t_classical", "t_active_end",
                               "t_end", "t_lost")},
    "nu_decay_rate": _real(), "joint_margin_min_deg": _real(),
    "joint_margin_joint": _whole(0, 5, optional=True), "frames": _whole(0, 2**63 - 1),
    "detections": _whole(0, 2**63 - 1), "robot": lambda v: v is None or _word(v),
    "bounded_periods": _whole(0, 2**63 - 1), "excitation_fallbacks": _whole(0, 2**63 - 1),
}
FIELD_KINDS = {"name": "a name", "status": "a name", "message": f"a string of at most {MAX_MESSAGE} characters",
               "robot": "a name", "joint_margin_joint": "a joint index 0 to 5 or null", "frames": "a count",
               "detections": "a count", "bounded_periods": "a count", "excitation_fallbacks": "a count",
               **dict.fromkeys(("converged", "early_stop", "alignment_forced", "nu_monotone_after_norm"), "a boolean")}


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


def _chooser(dist: dict) -> Callable[[Any], int | None]:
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


def _choice(value, dist: dict) -> int | None:
    return _chooser(dist)(value)


def _in_box(value, dist: dict) -> bool:
    low, high = dist["low"], dist["high"]
    if not _numeric(value):
        return False
    try:
        x, lo, hi = (np.asarray(v, dtype=float) for v in (value, low, high))
    except (TypeError, ValueError, OverflowError):
        return False
    slack = 1e-9 * np.maximum(1.0, np.abs(hi - lo))
    return x.shape == lo.shape and bool(np.all(np.isfinite(x))) and bool(np.all((x >= lo - slack) & (x <= hi + slack)))


def _check_record(record: Any, spec: StudySpec, where: str, spec_hash: str, choosers: dict | None = None) -> int:
    """The one validator of a journal line, for every reader (batch and summarize): the line's
    keys; its index an integer among the spec's scenarios; the spec's hash; its parameters keys
    of data/paper.toml, each varied key's value one the spec can produce (a value of its list or
    grid, inside its box); the spec's cases, each with its metrics of their types and bounds
    (METRIC_FIELDS: numbers finite and within a float's range, no unknown field that would
    shadow a column). Returns the index; ConfigError naming the file, the line and the field."""
    def bad(reason):
        raise ConfigError(f"{where}: {reason}; not a record of this study (move the folder away to start again)")

    if not isinstance(record, dict):
        bad("not a JSON object")
    extra = set(record) - RECORD_KEYS
    if extra:
        bad(f"unknown field {sorted(extra)[0]!r}")
    index = record.get("scenario")
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < spec.total:
        bad(f"scenario {_short(index)} is not a scenario of this study (0 to {spec.total - 1})")
    if record.get("spec") != spec_hash:
        bad(f"made by another spec (hash {_short(record.get('spec'))}, this study's {spec_hash})")
    parameters = record.get("parameters")
    if not isinstance(parameters, dict):
        bad("no parameters")
    unknown = [k for k in parameters if k not in KEYS]
    if unknown:
        from .config import RENAMED

        renamed = f" (a key of visp-active 0.1, now '{RENAMED[unknown[0]]}')" if unknown[0] in RENAMED else ""
        bad(f"parameter {_short(unknown[0])} is not a key of data/paper.toml{renamed}")
    choosers = choosers if choosers is not None else {k: _chooser(d) for k, d in spec.vary.items() if "low" not in d}
    for key, dist in spec.vary.items():
        if key not in parameters:
            bad(f"parameter '{key}' (varied) is missing")
        value = parameters[key]
        if ("low" in dist and not _in_box(value, dist)) or ("low" not in dist and choosers[key](value) is None):
            bad(f"parameter '{key}' = {_short(value)} is not a value the spec gives it")
    cases = record.get("cases")
    if not isinstance(cases, dict):
        bad(f"its cases are {_short(cases)}, not a table of the study's cases {list(spec.cases)}")
    if set(cases) != {str(c) for c in spec.cases}:
        bad(f"its cases {_short(sorted(cases) if isinstance(cases, dict) else cases)} are not the study's "
            f"{list(spec.cases)}")
    for case, m in cases.items():
        if not isinstance(m, dict):
            bad(f"case {case} is not a table of metrics")
        for key in (*RECORD_FIELDS, "name"):
            if key not in m:
                bad(f"case {case}: field '{key}' is missing")
        for key, value in m.items():
            check = METRIC_FIELDS.get(key)
            if check is None:
                bad(f"case {case}: unknown field {_short(key)}")
            if not check(value):
                kind = FIELD_KINDS.get(key, "a finite number or null" if key in ("nu_decay_rate", "joint_margin_min_deg")
                                       else "a finite number >= 0 or null")
                bad(f"case {case}: field '{key}' = {_short(value)} is not {kind}")
        if m["name"] != CASE_NAMES[int(case)]:
            bad(f"case {case}: named {_short(m['name'])}, not {CASE_NAMES[int(case)]!r}")
    return index


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def read_journal(path: Path, spec: StudySpec, cut: bool = False) -> dict[int, dict]:
    """The records of a study's runs.jsonl, each line checked against the spec (_check_record),
    duplicates allowed only when identical. A last line without its newline is the start of a
    record a kill cut: ignored, and with ``cut`` removed from the file. Read without following a
    symbolic link; ConfigError naming the file and the line for anything else."""
    records: dict[int, dict] = {}
    try:
        fd = _io.open_regular(path, os.O_RDWR if cut else os.O_RDONLY)
    except FileNotFoundError:
        return records
    except ValueError as err:
        raise ConfigError(str(err)) from None
    with os.fdopen(fd, "r+b" if cut else "rb") as f:
        data = f.read()
        end = data.rfind(b"\n") + 1
        if cut and end < len(data):  # a line cut by a kill: the scenario runs again
            f.truncate(end)
    lines, spec_hash = {}, spec.hash()[:16]
    choosers = {k: _chooser(d) for k, d in spec.vary.items() if "low" not in d}  # built once: O(1) a line
    for number, line in enumerate(data[:end].splitlines(), 1):
        where = f"{path}: line {number}"
        try:
            record = json.loads(line, parse_constant=_no_constant)
        except (ValueError, RecursionError) as err:
            reason = f" ({err})" if isinstance(err, ValueError) and "JSON number" in str(err) else ""
            raise ConfigError(f"{where}: not JSON{reason}; not a record of this study (move the folder away to start "
                              f"again)") from None
        if isinstance(record, dict) and LEGACY_SCENARIO in record and "scenario" not in record:
            record["scenario"] = record.pop(LEGACY_SCENARIO)  # a line of an earlier version: the same record
        index = _check_record(record, spec, where, spec_hash, choosers)
        if index in records and records[index] != record:
            raise ConfigError(f"{where}: scenario {index} recorded differently at line {lines[index]}")
        records[index], lines[index] = record, lines.get(index, number)
    return records


class _Journal:
    """DIR/runs.jsonl: one record per line, each appended with one write and fsync'd, so a kill
    leaves whole lines and at most the start of one; that start is cut on reopening. Holds the
    folder's lock while open; never written through a symbolic link."""

    def __init__(self, path: Path, lock, spec: StudySpec):
        self.path, self.lock = path, lock
        self.records = read_journal(path, spec, cut=True)
        try:
            self.fd = _io.open_regular(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        except ValueError as err:
            raise ConfigError(str(err)) from None

    def append(self, record: dict) -> None:
        line = (json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n").encode()
        written = os.write(self.fd, line)
        if written != len(line):  # a full disk can write part of it: the line is cut on reopening
            raise OSError(28, os.strerror(28), str(self.path))
        os.fsync(self.fd)
        self.records[record["scenario"]] = record

    def close(self) -> None:
        os.close(self.fd)
        self.lock.close()


def _failed(record: dict) -> bool:
    return any(m["status"] != "completed" for m in record["cases"].values())


class Study:
    """A population of scenarios run in parallel (a local process pool, or a Dask cluster), with
    its results as a pandas DataFrame; with ``out``, resumable from DIR/runs.jsonl."""

    def __init__(self, spec: StudySpec):
        self.spec = spec
        self.records: dict[int, dict] = {}
        #: of the last run(): scenarios found done (resumed), scenarios run, seconds running them; on
        #: a Dask cluster also the workers lost and the tasks retried (_DaskBatch)
        self.last_run = {"found": 0, "ran": 0, "seconds": 0.0, "workers_lost": 0, "retried": 0}

    @classmethod
    def from_spec(cls, spec: str | Path | dict) -> "Study":
        """From a TOML file or a dict of the same tables; ConfigError names the key when it is wrong."""
        return cls(StudySpec.from_dict(spec) if isinstance(spec, dict) else StudySpec.from_file(spec))

    def run(self, out: str | Path | None = None, workers: int | None = None, client=None,
            progress: bool | None = None) -> "Study":
        """Runs every scenario not done yet.

        ``out``: a folder for runs.jsonl (appended as scenarios finish, resumed on the next call,
        refused if it holds another spec), series/, and the summary files (summary.write_summary).
        ``workers``: processes of the local pool (default: the cores; 1 runs here, in this process).
        ``client``: a ``distributed.Client`` (or a scheduler address, "tcp://host:port") to run on
        a Dask cluster instead, in chunks of scenarios; ``last_run`` then counts the workers lost and
        the tasks retried, and a scenario that kills its worker is recorded "worker_died"
        (_DaskBatch). ``progress``: tqdm bar (default: when stderr is a terminal).
        """
        own_client = None
        if isinstance(client, str):  # checked (2) and reached (3) before the folder is touched
            own_client = client = connect_scheduler(client)
        try:
            journal = _open_study_dir(Path(out), self.spec) if out is not None else None
        except BaseException:
            if own_client is not None:
                own_client.close()
            raise
        try:
            done = dict(journal.records) if journal else dict(self.records)
            todo = (i for i in range(self.spec.total) if i not in done)  # lazily: a study may be large
            remaining = self.spec.total - len(done)
            failures = sum(_failed(r) for r in done.values())
            bar = ProgressBar(total=self.spec.total, initial=len(done), desc="scenarios", unit="scenario",
                              disable=None if progress is None else not progress)
            bar.set_postfix(failed=failures)
            inherited = (journal.fd, journal.lock.fileno()) if journal else ()
            self.last_run = {"found": len(done), "ran": 0, "seconds": 0.0, "workers_lost": 0, "retried": 0}
            start = time.perf_counter()
            for record in _execute(self.spec, todo, remaining, workers, client, inherited, self.last_run):
                series = record.pop("series", None)
                if journal:
                    if series is not None:
                        _write_series(Path(out), record["scenario"], series)
                    journal.append(record)
                done[record["scenario"]] = record
                self.last_run["ran"] += 1
                self.last_run["seconds"] = time.perf_counter() - start
                failures += _failed(record)
                bar.update()
                bar.set_postfix(failed=failures)
            bar.close()
            self.records = done
        finally:
            if journal:
                journal.close()
            if own_client is not None:
                own_client.close()
        if out is not None:
            from .summary import write_summary

            write_summary(Path(out), self.spec, self.records)
        return self

    @property
    def results(self):
        """One row per scenario and case: scenario, case, name, the varied settings (vectors as one
        column per component) and the metrics."""
        return results_frame(self.spec, self.records)

    def summary(self, claims: bool = False) -> dict:
        """The summary.json document (summary.summarize), with the claims (summary.study_claims)
        when ``claims``."""
        from .summary import study_claims, summarize

        return summarize(self.spec, self.records, claims=study_claims(self.spec, self.records) if claims else None)

    def claims(self) -> dict:
        """Each claim of visp_active.sweep.CLAIMS over the scenarios done (summary.study_claims)."""
        from .summary import study_claims

        return study_claims(self.spec, self.records)

    def plot_summary(self, path: str | Path | None = None, by: str | None = None):
        """ECDFs of t_nu_1pct and of z_final and the success rates, per case or, with ``by`` (a
        varied key; a vector's component as "poses.initial[2]"), per value or quartile of it
        (summary.plot_summary); returns the Figure."""
        from .summary import plot_summary

        return plot_summary(self.results, self.spec, path, by=by)

    def compare(self, other: "Study"):
        """``other`` (B) against this study (A) over the scenarios done in both, matched scenario
        by scenario: a visp_active.compare.Comparison (ConfigError when their draws differ)."""
        from .compare import Comparison

        return Comparison(self, other)


WORKERS_PER_CORE = 4  # the most local workers: this many per core (and never more than the scenarios left)


def workers_for(workers: int | None, remaining: int) -> int:
    """The local pool's size: ``workers`` (default: the cores), at most the scenarios left and
    WORKERS_PER_CORE per core; ValueError for anything but a positive integer."""
    cores = os.cpu_count() or 1
    if workers is None:
        workers = cores
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    return max(1, min(workers, remaining, WORKERS_PER_CORE * cores))


def _execute(spec: StudySpec, todo: Iterable[int], remaining: int, workers: int | None, client,
             inherited: tuple[int, ...] = (), stats: dict | None = None) -> Iterator[dict]:
    """Records of the scenarios ``todo`` (``remaining`` of them), as they finish; ``inherited``:
    this process's file descriptors that the workers must not keep open (the study folder's lock
    and journal); ``stats``: on a Dask ``client``, gets what the cluster lost (_DaskBatch)."""
    workers = workers_for(workers, max(1, remaining))
    if remaining == 0:
        return
    text = json.dumps(spec.canonical(), sort_keys=True)
    if client is not None:
        yield from _DaskBatch(spec, text, todo, remaining, client, {} if stats is None else stats)
        return
    if workers == 1:
        for i in todo:
            yield run_scenario(text, i)
        return
    pool = _pool(workers, inherited)
    try:
        yield from _bounded(pool, text, todo, 4 * workers)
    except BaseException:  # interrupted or failed: the workers are stopped, not waited for
        for process in list(getattr(pool, "_processes", {}).values()):
            process.kill()
        manager = getattr(pool, "_executor_manager_thread", None)
        pool.shutdown(wait=False, cancel_futures=True)
        # Python 3.11's exit hook wakes the pool's manager thread through a pipe the thread may be
        # closing at that moment ("Exception ignored ... Bad file descriptor" on stderr, fixed in
        # 3.12): with its workers killed the thread ends at once, so it is waited for here.
        if manager is not None:
            manager.join(timeout=10)
        raise
    pool.shutdown(wait=True)


def _pool(workers: int, inherited: tuple[int, ...]) -> ProcessPoolExecutor:
    """The local pool. Its workers are forked from this process when it runs no other thread:
    they start at once, with ViSP's libraries already loaded. Otherwise (a notebook, a program
    with threads of its own) fork could copy a lock another thread holds, and they come from a
    fork server, a fresh interpreter that first loads the ~270 shared libraries ViSP links
    (0.4 s on the 2-core reference machine, a tenth of a 100-scenario study), and that never
    imports the caller's script (_WorkerContext)."""
    if threading.active_count() == 1:
        method, context = "fork", get_context("fork")
    else:
        method, context = "forkserver", _WorkerContext()
    return ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_worker_init, initargs=(method, os.getpid(), inherited))


_MAIN_LOCK = threading.Lock()


class _WorkerProcess(multiprocessing.context.ForkServerProcess):
    """A fork server's process that does not import the caller's __main__. multiprocessing
    re-runs the main script in every new interpreter (to find functions pickled from it), so a
    script calling Study.run() without an ``if __name__ == "__main__":`` guard would run again in
    each worker and start pools of its own there. A worker runs only visp_active's functions:
    while it is started, __main__ is given a spec named "__main__", which multiprocessing reads
    as "nothing to import"."""

    def start(self):
        main = sys.modules["__main__"]
        with _MAIN_LOCK:
            had, spec = hasattr(main, "__spec__"), getattr(main, "__spec__", None)
            main.__spec__ = importlib.machinery.ModuleSpec("__main__", None)
            try:
                super().start()
            finally:
                if had:
                    main.__spec__ = spec
                else:
                    del main.__spec__


class _WorkerContext(multiprocessing.context.ForkServerContext):
    """The fork server's start method, with _WorkerProcess as its Process."""

    Process = _WorkerProcess


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _worker_init(method: str, batch: int, inherited: tuple[int, ...]) -> None:
    """A worker dies with its parent (the batch, or the fork server, which exits with the
    batch): killed alone, a batch leaves no orphan blocked forever on its task queue. A forked
    worker also closes its copies of the folder's lock and journal, which would keep the folder
    locked while it lives."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the batch's to handle: it stops the workers
    if method == "fork":
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the batch's handler, which would raise here
        for fd in inherited:
            os.close(fd)
    if ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if method == "fork" and os.getppid() != batch:  # the batch died before prctl
        os._exit(1)


SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler_address(address: Any) -> str:
    """A Dask scheduler's address as --scheduler takes it: [SCHEME://]HOST:PORT (SCHEME one of
    SCHEDULER_SCHEMES, tcp by default; HOST a name, an IPv4 address or a bracketed IPv6 one; PORT
    1 to 65535). ConfigError naming it otherwise: checked before anything is written."""
    import re

    def bad(reason):
        raise ConfigError(f"--scheduler {_short(address)}: {reason}; expected tcp://HOST:PORT")

    if not isinstance(address, str) or not address.strip():
        bad("an empty address")
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme not in SCHEDULER_SCHEMES:
        bad(f"unknown scheme {scheme!r} (known: {', '.join(SCHEDULER_SCHEMES)})")
    match = re.fullmatch(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9._-]{0,252}))(?::([0-9]{1,5}))?", rest)
    if match is None:
        bad("not a host and a port")
    port = match.group(2)
    if port is None or not 1 <= int(port) <= 65535:
        bad(f"the port must be 1 to 65535, got {port or 'none'}")
    return address


def connect_scheduler(address: str):
    """A distributed.Client of the scheduler at ``address`` (checked by check_scheduler_address):
    EnvironmentFailure (exit 3) naming it when it cannot be reached."""
    check_scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:
        from ._errors import EnvironmentFailure

        raise EnvironmentFailure(f"--scheduler {address}: the distributed package is not installed") from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError, ValueError) as err:
        from ._errors import EnvironmentFailure

        raise EnvironmentFailure(f"--scheduler {address}: cannot reach the Dask scheduler ({err})") from None


# A Dask task is a chunk of scenarios, sized from their measured time (docs/performance.md: with a
# task per scenario, Dask's own work took 20 to 30 % of two cores).
DASK_TASK_S = 0.5  # a chunk's target time: a task costs ~10 ms of CPU (scheduler, client, worker), 2 % of it
DASK_TAIL = 4  # scenarios not sent yet go in at least this many tasks per worker thread: the workers end together
DASK_QUEUED = 2  # tasks in flight per worker thread: the one it runs and the next, already on the worker
DASK_TIMINGS = 256  # the latest scenarios' times, whose median sizes the chunks (a worker's first, which loads
# ViSP's libraries, is not typical)
MAX_DEATHS = 2  # a scenario run alone whose worker died under it this many times is recorded "worker_died"


def _run_chunk(text: str, indices: list[int], topic: str) -> tuple[list[dict], list[float]]:
    """A Dask task: the records of scenarios ``indices`` of the study ``text`` (canonical JSON) and
    the seconds each took. It first logs its start under ``topic`` on the scheduler and waits for
    the answer, so that a worker dying at once still leaves the start behind: from these the batch
    counts each task's attempts, which tells a scenario that kills its worker from one that was only
    queued on a worker that died."""
    from distributed import get_client, get_worker

    worker = get_worker()
    get_client().log_event(topic, {"key": worker.get_current_task(), "worker": worker.address})
    records, seconds = [], []
    for i in indices:
        start = time.perf_counter()
        records.append(run_scenario(text, i))
        seconds.append(time.perf_counter() - start)
    return records, seconds


class _DaskBatch:
    """Scenarios ``todo`` (``remaining`` of them) of ``spec`` on a Dask cluster: chunks in flight
    (DASK_QUEUED per worker thread), their records yielded as each chunk finishes. A task whose
    worker dies is run again by the scheduler (its distributed.scheduler.allowed-failures); once it
    gives up (KilledWorker), a chunk that had started is split and its scenarios run alone, one
    that never started is sent again, and a scenario alone that had MAX_DEATHS workers die under it
    is recorded with status "worker_died".

    ``stats`` gets "workers_lost" (workers that died under a task of this batch, or that left the
    cluster unannounced after running one) and "retried" (task attempts started again after their
    worker died, and tasks sent again in place of one the scheduler gave up on)."""

    def __init__(self, spec: StudySpec, text: str, todo: Iterable[int], remaining: int, client, stats: dict):
        import uuid
        from collections import Counter, deque

        self.spec, self.text, self.todo, self.unsent, self.client = spec, text, iter(todo), remaining, client
        self.stats = stats
        # one topic per batch: the scheduler keeps at most distributed.admin.low-level-log-length events of it
        self.topic = f"visp-active-{uuid.uuid4().hex}"
        self.keys = itertools.count()
        self.tasks: dict[str, tuple[Any, list[int]]] = {}  # in flight: key -> (future, scenarios)
        self.starts: dict[str, list[str]] = {}  # key -> the workers its attempts started on
        self.seen: set[str] = set()  # every worker an attempt started on
        self.lost: set[str] = set()
        self.again: deque[list[int]] = deque()  # chunks to send before new ones
        self.deaths: Counter[int] = Counter()  # scenario run alone -> attempts whose worker died under it
        self.timings: deque[float] = deque(maxlen=DASK_TIMINGS)

    def _started(self, event) -> None:
        """In the client's event loop, before the task's result: an attempt began on a worker."""
        message = event[1]
        self.starts.setdefault(message["key"], []).append(message["worker"])
        self.seen.add(message["worker"])

    def _next_chunk(self, threads: int) -> list[int]:
        if self.again:
            return self.again.popleft()
        size = 1  # until a scenario's time is measured
        if self.timings:
            size = min(max(1, round(DASK_TASK_S / max(statistics.median(self.timings), 1e-6))),
                       math.ceil(self.unsent / (DASK_TAIL * threads)))
        chunk = list(itertools.islice(self.todo, max(1, size)))
        self.unsent -= len(chunk)
        return chunk

    def _fill(self, done) -> None:
        threads = max(1, sum(self.client.nthreads().values()))  # the cluster may grow or shrink
        while len(self.tasks) < DASK_QUEUED * threads:
            chunk = self._next_chunk(threads)
            if not chunk:
                return
            key = f"{self.topic}-{next(self.keys)}"
            future = self.client.submit(_run_chunk, self.text, chunk, self.topic, key=key)
            self.tasks[key] = (future, chunk)
            done.add(future)

    def _died_under(self, workers: list[str]) -> None:
        self.lost.update(workers)
        self.stats["workers_lost"] = len(self.lost)

    def _finished(self, future) -> list[dict]:
        """The records a finished task gives (none when its scenarios are sent again)."""
        from distributed import KilledWorker

        chunk = self.tasks.pop(future.key)[1]
        ran = self.starts.pop(future.key, [])
        self.stats["retried"] += max(0, len(ran) - 1)
        if future.status == "finished":
            records, seconds = future.result()
            self.timings.extend(seconds)
            self._died_under(ran[:-1])  # every attempt before the last
            return records
        if not isinstance(future.exception(), KilledWorker):
            future.result()  # the task's own error, raised as the local pool raises it
        self._died_under(ran)
        if len(chunk) > 1:  # split, to find the scenario that kills; or the same, if it never ran
            self.again.extend([[i] for i in chunk] if ran else [chunk])
            self.stats["retried"] += len(chunk) if ran else 1
            return []
        i = chunk[0]
        self.deaths[i] += len(ran)
        if self.deaths[i] < MAX_DEATHS:
            self.again.append(chunk)
            self.stats["retried"] += 1
            return []
        return [failed_record(self.spec, i, "worker_died",
                              f"scenario {i}, run alone, killed its Dask worker {self.deaths[i]} times (the worker "
                              f"died while running it); not run again")]

    def _count_gone(self) -> None:
        """Workers that ran a task of this batch and have left the cluster, without the scheduler
        retiring them, though none died under a task (killed between two): lost too."""
        for worker in self.seen - self.lost - set(self.client.nthreads()):
            retired = any(isinstance(m, dict) and m.get("action") == "remove-worker" and m.get("expected")
                          for _, m in self.client.get_events(worker))
            if not retired:
                self._died_under([worker])

    def __iter__(self) -> Iterator[dict]:
        from distributed import as_completed

        self.stats.update(workers_lost=0, retried=0)
        self.client.subscribe_topic(self.topic, self._started)
        try:
            done = as_completed()
            self._fill(done)
            for future in done:
                records = self._finished(future)
                self._fill(done)  # before the records are journaled: the workers are not kept waiting
                yield from records
            self._count_gone()
        finally:
            self.client.unsubscribe_topic(self.topic)
            if self.tasks:  # interrupted, or a task failed: the rest is not wanted
                self.client.cancel([f for f, _ in self.tasks.values()])


def _bounded(pool: ProcessPoolExecutor, text: str, todo: Iterable[int], width: int) -> Iterator[dict]:
    """The scenarios ``todo`` of the study ``text`` on the local pool, at most ``width`` in flight;
    yields records as they finish."""
    todo = iter(todo)
    pending = {pool.submit(run_scenario, text, i) for i in itertools.islice(todo, width)}
    while pending:
        finished = wait(pending, return_when=FIRST_COMPLETED).done
        pending -= finished
        for future in finished:
            yield future.result()
        pending |= {pool.submit(run_scenario, text, i) for i in itertools.islice(todo, len(finished))}


def _open_study_dir(out: Path, spec: StudySpec) -> _Journal:
    """Creates or reopens a study folder: refuses a path that cannot be one (_io.check_output_path:
    a link, inside another output, a folder of other files or of another kind of output), another
    spec (by hash), records without their study.json, one of its own names taken by something
    else (a folder, a pipe, a link where series/ goes), and a folder in use (the path's one lock,
    _io.output_lock, which paper takes too)."""
    try:
        out = _io.check_output_path(out, "study", "--out")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        lock = _io.output_lock(out, "--out")  # before the folder is made: a refused run makes nothing
    except ValueError as err:
        raise ConfigError(str(err)) from None
    except OSError as err:
        raise _io.environment_failure(err, "--out", out) from None
    try:
        try:
            _io.check_output_path(out, "study", "--out")  # again, now that we hold the lock
            out.mkdir(exist_ok=True)
            _check_own_names(out, spec)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        meta = out / "study.json"
        if meta.exists() or meta.is_symlink():
            stored = _read_study_json(meta)
            _stored_spec(stored, meta)  # what summarize reads: the same checks, so batch cannot pass what it refuses
            if stored.get("hash") != spec.hash():
                raise ConfigError(f"--out {out}: holds the results of another study spec (hash {stored.get('hash')}); "
                                  f"give another folder, or the same spec to resume")
        elif (out / "runs.jsonl").exists() and (out / "runs.jsonl").stat().st_size > 0:
            raise ConfigError(f"--out {out}: runs.jsonl without its study.json: the records cannot be checked against "
                              f"this spec; restore study.json or give another folder")
        else:
            with _io.naming(out):
                _io.write_text(meta, json.dumps({"hash": spec.hash(), "spec": spec.canonical()}, indent=1) + "\n")
        if not (out / _io.MARKER).exists():
            with _io.naming(out):
                _io.write_text(out / _io.MARKER, json.dumps({"kind": "study"}) + "\n")
        return _Journal(out / "runs.jsonl", lock, spec)
    except OSError as err:
        lock.close()
        if err.errno in _ENVIRONMENT_ERRNOS:
            raise _io.environment_failure(err, "--out", out) from None
        raise
    except BaseException:
        lock.close()
        raise


def _check_own_names(out: Path, spec: StudySpec) -> None:
    """The names a study folder's files take are free for them, before anything runs: each of
    study.json, runs.jsonl, runs.parquet, summary.json, summary.png and .visp-active a regular
    file if it exists (a link is replaced, never written through); series/ a real folder (not a
    link, not a file). BadPath naming the path otherwise."""
    import stat

    for name in (*_io.STUDY_FILES, _io.MARKER):
        path = out / name
        try:
            mode = os.lstat(path).st_mode
        except FileNotFoundError:
            continue
        if stat.S_ISLNK(mode) and name in ("runs.jsonl", "study.json", _io.MARKER):
            raise _io.BadPath(f"{path}: is a symbolic link; visp-active writes only files it creates there")
        if not stat.S_ISREG(mode) and not stat.S_ISLNK(mode):
            raise _io.BadPath(f"{path}: not a regular file (a folder, a pipe, a device or a socket); visp-active "
                              f"writes its {name} there")
    series = out / "series"
    if series.is_symlink() or (series.exists() and not series.is_dir()):
        raise _io.BadPath(f"{series}: not a folder visp-active made (a symbolic link or a file); it writes the "
                          f"time series there")


def _read_study_json(meta: Path) -> dict:
    """study.json, checked: ConfigError naming it when it is damaged, not a regular file, or a link."""
    try:
        fd = _io.open_regular(meta, os.O_RDONLY)
        with os.fdopen(fd, "rb") as f:
            data = f.read(16 << 20)
        stored = json.loads(data, parse_constant=_no_constant)
    except ValueError as err:
        if isinstance(err, _io.BadPath):
            raise ConfigError(str(err)) from None
        raise ConfigError(f"{meta}: damaged ({err}); not a study.json visp-active wrote") from None
    except RecursionError:
        raise ConfigError(f"{meta}: damaged (nested too deeply); not a study.json visp-active wrote") from None
    if not isinstance(stored, dict) or not isinstance(stored.get("hash"), str) or not isinstance(stored.get("spec"), dict):
        raise ConfigError(f"{meta}: damaged (no hash and spec); not a study.json visp-active wrote")
    return stored


def _no_constant(name: str):
    """json's NaN, Infinity and -Infinity, which visp-active never writes (it writes null)."""
    raise ValueError(f"{name} is not a JSON number")


def _write_series(out: Path, index: int, series: dict) -> None:
    """series/scenario_NNNNNN.npz, written through a descriptor of the series/ folder opened
    without following a link (O_NOFOLLOW | O_DIRECTORY): a link put there, even after the
    check, is refused, its target untouched; the file made exclusively (O_EXCL) and renamed in."""
    folder = out / "series"
    try:
        folder.mkdir(exist_ok=True)
        dfd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except (NotADirectoryError, FileExistsError) as err:
        raise ConfigError(f"{folder}: not a folder visp-active made (a symbolic link or a file)") from err
    except OSError as err:
        if err.errno == 40:  # ELOOP: a link
            raise ConfigError(f"{folder}: not a folder visp-active made (a symbolic link or a file)") from None
        raise
    arrays = {f"case{c}_{name}": np.asarray(v, dtype=float) for c, s in series.items() for name, v in s.items()}
    name = f"scenario_{index:06d}.npz"
    tmp = f".{name}.{os.getpid()}.{threading.get_ident()}.tmp"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666, dir_fd=dfd)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez_compressed(f, **arrays)
            os.replace(tmp, name, src_dir_fd=dfd, dst_dir_fd=dfd)
        except BaseException:
            try:
                os.unlink(tmp, dir_fd=dfd)
            except OSError:
                pass
            raise
    except OSError as err:
        if err.filename:
            raise
        raise OSError(err.errno, err.strerror, str(folder / name)) from err
    finally:
        os.close(dfd)


def _load_records(out: Path) -> tuple[StudySpec, dict[int, dict]]:
    try:
        _io.check_path_text(os.fspath(out), "study folder")  # a name the system cannot take: 2, not an OSError
    except ValueError as err:
        raise ConfigError(str(err)) from None
    meta = out / "study.json"
    if not out.is_dir():
        raise ConfigError(f"{out}: not a folder")
    if not meta.exists():
        raise ConfigError(f"{out}: no study.json: not a batch folder")
    stored = _read_study_json(meta)
    spec = _stored_spec(stored, meta)
    return spec, read_journal(out / "runs.jsonl", spec)


def _stored_spec(stored: dict, meta: Path) -> StudySpec:
    """The spec of a study.json, validated as a spec file is and matching its hash: ConfigError
    naming it otherwise (batch and summarize alike)."""
    spec = StudySpec.from_dict(stored["spec"], str(meta))
    if spec.hash() != stored["hash"]:
        raise ConfigError(f"{meta}: its spec does not match its hash; damaged")
    return spec


def results_frame(spec: StudySpec, records: dict[int, dict]):
    import pandas as pd

    rows = []
    for index, record in sorted(records.items()):
        varied = {}
        for key in spec.vary:
            value = record["parameters"].get(key)
            if isinstance(value, list):
                varied.update({f"{key}[{j}]": v for j, v in enumerate(value)})
            else:
                varied[key] = value
        for case, m in sorted(record["cases"].items()):
            nu_rel = m["nu_final"] / m["nu0"] if m["nu_final"] is not None and m["nu0"] else None
            row = {"scenario": index, "case": int(case), **varied, **m, "nu_final_rel": nu_rel,
                   STRICT: nu_rel is not None and nu_rel <= STRICT_TOLERANCE}
            row["scenario"], row["case"] = index, int(case)  # the columns of the table, whatever a record holds
            rows.append(row)
    frame = pd.DataFrame(rows)
    # one column order whoever wrote the table (records fresh from a run or read back sorted):
    # the scenario, the case, the varied keys by name, then the fields by name
    varied = [c for key in sorted(spec.vary) for c in frame.columns if c == key or c.startswith(key + "[")]
    first = ["scenario", "case", *varied]
    frame = frame[[c for c in first if c in frame] + sorted(c for c in frame.columns if c not in first)]
    if "converged" in frame:  # one meaning: simulation.converged_tolerance (a record's "converged")
        frame["converged"] = frame["converged"].fillna(False).astype(bool)
    return frame
