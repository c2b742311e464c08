"""A study's folder and its journal: runs.jsonl's records checked line by line against the spec,
appended whole, cut where a kill cut them; study.json, the series, the folder's lock."""
from __future__ import annotations

import json
import math
import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import _io
from .._errors import ENVIRONMENT_ERRNOS
from ..config import KEYS, ConfigError, short
from ..results import CASE_NAMES
from .spec import StudySpec, chooser, in_box

__all__ = ["Journal", "StudyRecords", "check_record", "failed", "failed_record", "load_records", "open_study_dir", "read_journal",
           "representable", "write_series"]

RECORD_FIELDS = ("status", "message", "nu0", "nu_final", "t_nu_1pct", "z0", "z_final", "t_z_10pct", "converged")
RECORD_KEYS = {"scenario", "spec", "parameters", "cases"}  # a journal line's keys (series go to series/)
# The scenario's field was "index" in the journals of visp-active 0.2 up to issue 18; those still read.
LEGACY_SCENARIO = "index"
MAX_MESSAGE = 4096  # a case's message, in characters: the C++ messages are one line


# A metric's magnitude: 0, or within [METRIC_TINY, METRIC_HUGE]. Every quantity the summary,
# compare and the figures derive from metrics, up to four of them multiplied or divided (compare's
# ratio of two studies' nu_final / nu0, a decade of a log axis, a bootstrap interpolation), then
# stays a finite float of full precision (1e-200 to 1e200); no run's metric is near either end (a
# time in s, an error or a speed that went anywhere near 1e50 diverged long before; a converged
# error stops at rounding's 1e-18 or at 0).
METRIC_TINY, METRIC_HUGE = 1e-50, 1e50


def representable(x: float) -> float:
    """A run's metric as the journal holds it: magnitudes under METRIC_TINY are 0 and over
    METRIC_HUGE are METRIC_HUGE (with its sign), so that every record a run writes is one its
    readers take (check_record). Not finite: as it is (json_safe makes it null)."""
    if not math.isfinite(x):
        return x
    if abs(x) < METRIC_TINY:
        return 0.0
    return math.copysign(METRIC_HUGE, x) if abs(x) > METRIC_HUGE else x


def _real(low: float | None = None, optional: bool = True) -> Callable[[Any], bool]:
    """A metric field that is a JSON number (not a boolean), 0 or of a magnitude within
    [METRIC_TINY, METRIC_HUGE] (an integer of 400 digits is not), at least ``low``; or null when
    ``optional``."""
    def check(value):
        if value is None:
            return optional
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        try:
            x = float(value)
        except OverflowError:
            return False
        return (x == 0 or METRIC_TINY <= abs(x) <= METRIC_HUGE) and (low is None or x >= low)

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
                               "t_nu_1pct", "t_nu_reached", "t_z_10pct", "t_z_20pct", "t_switch", "t_classical", "t_active_end",
                               "t_end", "t_lost")},
    "nu_decay_rate": _real(), "joint_margin_min_deg": _real(),
    "nu_rise_after_norm": _real(0.0), "nu_floor": _real(0.0),
    "joint_margin_joint": _whole(0, 5, optional=True), "frames": _whole(0, 2**63 - 1),
    "detections": _whole(0, 2**63 - 1), "robot": lambda v: v is None or _word(v),
    "bounded_periods": _whole(0, 2**63 - 1), "excitation_fallbacks": _whole(0, 2**63 - 1),
}
FIELD_KINDS = {"name": "a name", "status": "a name", "message": f"a string of at most {MAX_MESSAGE} characters",
               "robot": "a name", "joint_margin_joint": "a joint index 0 to 5 or null", "frames": "a count",
               "detections": "a count", "bounded_periods": "a count", "excitation_fallbacks": "a count",
               **dict.fromkeys(("converged", "early_stop", "alignment_forced", "nu_monotone_after_norm"), "a boolean")}


def check_record(record: Any, spec: StudySpec, where: str, spec_hash: str, choosers: dict | None = None) -> int:
    """The one validator of a journal line, for every reader (batch and summarize): the line's
    keys; its index an integer among the spec's scenarios; the spec's hash; its parameters keys
    of data/paper.toml, each varied key's value one the spec can produce (a value of its list or
    grid, inside its box); the spec's cases, each with its metrics of their types and bounds
    (METRIC_FIELDS: numbers 0 or within [METRIC_TINY, METRIC_HUGE] in magnitude, no unknown field that would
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
        bad(f"scenario {short(index)} is not a scenario of this study (0 to {spec.total - 1})")
    if record.get("spec") != spec_hash:
        bad(f"made by another spec (hash {short(record.get('spec'))}, this study's {spec_hash})")
    parameters = record.get("parameters")
    if not isinstance(parameters, dict):
        bad("no parameters")
    unknown = [k for k in parameters if k not in KEYS]
    if unknown:
        from ..config import RENAMED

        renamed = f" (a key of visp-active 0.1, now '{RENAMED[unknown[0]]}')" if unknown[0] in RENAMED else ""
        bad(f"parameter {short(unknown[0])} is not a key of data/paper.toml{renamed}")
    choosers = choosers if choosers is not None else {k: chooser(d) for k, d in spec.vary.items() if "low" not in d}
    for key, dist in spec.vary.items():
        if key not in parameters:
            bad(f"parameter '{key}' (varied) is missing")
        value = parameters[key]
        if ("low" in dist and not in_box(value, dist)) or ("low" not in dist and choosers[key](value) is None):
            bad(f"parameter '{key}' = {short(value)} is not a value the spec gives it")
    cases = record.get("cases")
    if not isinstance(cases, dict):
        bad(f"its cases are {short(cases)}, not a table of the study's cases {list(spec.cases)}")
    if set(cases) != {str(c) for c in spec.cases}:
        bad(f"its cases {short(sorted(cases) if isinstance(cases, dict) else cases)} are not the study's "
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
                bad(f"case {case}: unknown field {short(key)}")
            if not check(value):
                size = f"0 or of a magnitude from {METRIC_TINY:g} to {METRIC_HUGE:g}"
                kind = FIELD_KINDS.get(key, f"a number ({size}) or null" if key in ("nu_decay_rate", "joint_margin_min_deg")
                                       else f"a number >= 0 ({size}) or null")
                bad(f"case {case}: field '{key}' = {short(value)} is not {kind}")
        if m["name"] != CASE_NAMES[int(case)]:
            bad(f"case {case}: named {short(m['name'])}, not {CASE_NAMES[int(case)]!r}")
    return index


def read_journal(path: Path, spec: StudySpec, cut: bool = False) -> dict[int, dict]:
    """The records of a study's runs.jsonl, each line checked against the spec (check_record),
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
    choosers = {k: chooser(d) for k, d in spec.vary.items() if "low" not in d}  # built once: O(1) a line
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
        index = check_record(record, spec, where, spec_hash, choosers)
        if index in records and records[index] != record:
            raise ConfigError(f"{where}: scenario {index} recorded differently at line {lines[index]}")
        records[index], lines[index] = record, lines.get(index, number)
    return records


class Journal:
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


def failed(record: dict) -> bool:
    return any(m["status"] != "completed" for m in record["cases"].values())


def failed_record(spec: StudySpec, index: int, status: str, message: str) -> dict:
    """The record of scenario ``index`` when its cases could not run: every case with ``status``
    and ``message``, its metrics null, not converged (nor monotone); the parameters the spec gives it."""
    cases = {str(c): {**dict.fromkeys(RECORD_FIELDS), "name": CASE_NAMES[c], "status": status, "message": message,
                      "converged": False, "nu_monotone_after_norm": False} for c in spec.cases}
    return _io.json_safe({"scenario": index, "spec": spec.hash()[:16], "parameters": spec.parameters(index),
                       "cases": cases})


def open_study_dir(out: Path, spec: StudySpec) -> Journal:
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
        return Journal(out / "runs.jsonl", lock, spec)
    except OSError as err:
        lock.close()
        if err.errno in ENVIRONMENT_ERRNOS:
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


def write_series(out: Path, index: int, series: dict) -> None:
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


@dataclass
class StudyRecords:
    """A study's spec and the records done: what the analysis reads (a Study has both too)."""

    spec: StudySpec
    records: dict[int, dict]


def load_records(out: Path) -> tuple[StudySpec, dict[int, dict]]:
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
