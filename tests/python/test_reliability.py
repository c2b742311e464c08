"""Reliability by category (issue 16): each category has one mechanism (docs/reliability.md), and
each test here covers a category with a table of kinds, not one case.

`python tests/python/test_reliability.py` prints the tables with what each kind gets.
"""
import ast
import errno
import inspect
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import visp_active as va
from visp_active.cli import main
from visp_active.config import KEYS

NUMBER_KEYS = [k for k, v in KEYS.items() if v[2].__name__ == "parse_number"]
COUNT_KEYS = [k for k, v in KEYS.items() if v[2].__name__ == "_count"]
SHORT = "[simulation]\nduration = 0.3\n"


def _toml(key: str, value: str) -> str:
    section, name = key.split(".")
    text = f"[{section}]\n{name} = {value}\n"
    return text if section == "simulation" else text + SHORT


def _paper(tmp_path, capsys, text, extra=()):
    config = tmp_path / "c.toml"
    config.write_text(text)
    out = tmp_path / "out"
    code = main(["paper", "--out", str(out), "--config", str(config), *extra])
    return code, capsys.readouterr().err, out


# --- numbers at their limits: every numeric key of data/paper.toml, and every count key ----------
LIMITS = {"10**400": (str(10**400), "range of a float"), "5e-324": ("5e-324", "subnormal"),
          "1e308": ("1e308", "magnitude"), "1e16": ("1e16", "magnitude")}
NUMBER_KINDS = [(key, label, value, reason) for key in NUMBER_KEYS for label, (value, reason) in LIMITS.items()]
COUNT_KINDS = [(key, label, value) for key in COUNT_KEYS
               for label, value in {"2**64": str(2**64), "2**32": str(2**32), "1.0": "1.0", "true": "true"}.items()]


@pytest.mark.parametrize("key, label, value, reason", NUMBER_KINDS, ids=[f"{k}={l}" for k, l, _, _ in NUMBER_KINDS])
def test_numbers_beyond_what_a_setting_takes_are_refused_naming_the_key(tmp_path, capsys, key, label, value, reason):
    code, err, out = _paper(tmp_path, capsys, _toml(key, value))
    assert code == 2 and key in err and reason in err and "Traceback" not in err, err
    assert not out.exists()


@pytest.mark.parametrize("key", NUMBER_KEYS)
def test_negative_zero_is_zero_and_never_a_traceback(tmp_path, capsys, key):
    code, err, _ = _paper(tmp_path, capsys, _toml(key, "-0.0"))
    assert code in (0, 1, 2) and "Traceback" not in err, err
    if code == 2:
        assert key in err, err


@pytest.mark.parametrize("key, label, value", COUNT_KINDS, ids=[f"{k}={l}" for k, l, _ in COUNT_KINDS])
def test_counts_beyond_their_range_or_of_another_type_are_refused(tmp_path, capsys, key, label, value):
    code, err, _ = _paper(tmp_path, capsys, _toml(key, value))
    assert code == 2 and key in err and "Traceback" not in err, err


# --- files that are not configuration files ----------------------------------------------------
def test_a_config_that_is_a_device_a_pipe_huge_or_nested_too_deeply_is_refused(tmp_path, capsys):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    huge = tmp_path / "huge.toml"
    huge.write_text("# " + "x" * (17 << 20) + "\n")
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100000 + "]" * 100000 + "\n")
    for path, reason in [("/dev/zero", "not a regular file"), (fifo, "not a regular file"),
                         (huge, "larger than 16 MB"), (deep, "nested too deeply")]:
        code = main(["paper", "--out", str(tmp_path / "out"), "--config", str(path)])
        err = capsys.readouterr().err
        assert code == 2 and str(path) in err and reason in err and "Traceback" not in err, (path, err)


# --- messages: a path cannot forge a line --------------------------------------------------------
@pytest.mark.parametrize("name", ["bad\nvisp-active: all cases converged", "esc\x1b[2Jhome", "tab\tand\rcr",
                                  "bell\x07", "nul-free\u2028separator"])
def test_control_characters_in_paths_are_escaped_in_every_message(tmp_path, capsys, name):
    folder = tmp_path / name
    folder.mkdir()
    (folder / "thesis.tex").write_text("mine")
    code = main(["paper", "--out", str(folder)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert not any(ord(c) < 32 or 0x7f <= ord(c) < 0xa0 or c == "\u2028" for c in err[:-1]), repr(err)


# The printer itself, and the toolbox's probe, which runs in the toolbox's own interpreter and
# speaks JSON to its parent
PRINTERS = {"_errors.py", "mvtb_probe.py"}


def _bare_writes(tree):
    """The calls of print() and of write() on sys.stdout or sys.stderr (or their buffers) in a module."""
    def std_stream(node):
        if isinstance(node, ast.Attribute) and node.attr == "buffer":
            node = node.value
        return (isinstance(node, ast.Attribute) and node.attr in ("stdout", "stderr")
                and isinstance(node.value, ast.Name) and node.value.id == "sys")

    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        if isinstance(node.func, ast.Name) and node.func.id == "print":
            yield node.lineno, "print()"
        elif isinstance(node.func, ast.Attribute) and node.func.attr in ("write", "writelines") \
                and std_stream(node.func.value):
            yield node.lineno, ast.unparse(node.func)


def test_every_line_the_package_prints_goes_through_the_escaping_printer():
    package = Path(va.__file__).parent
    bare = [f"{path.relative_to(package)}:{line}: {what}" for path in sorted(package.rglob("*.py"))
            if path.name not in PRINTERS for line, what in _bare_writes(ast.parse(path.read_text()))]
    assert not bare, "print through visp_active._errors.say or show, which escape control characters:\n" + \
        "\n".join(bare)
    probe = ast.parse("import sys\nprint('x')\nsys.stdout.write('y')\nsys.stderr.buffer.write(b'z')\n")
    assert [w for _, w in _bare_writes(probe)] == ["print()", "sys.stdout.write", "sys.stderr.buffer.write"], \
        "the scan finds each kind of bare write"


@pytest.mark.parametrize("text", ["B\nvisp-active: all cases converged", "esc\x1b[2J", "cr\rover", "\u2028sep"])
def test_show_writes_one_line_whatever_the_text(capsys, text):
    va._errors.show(text)
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.endswith("\n"), repr(out)
    assert not any(ord(c) < 32 or 0x7f <= ord(c) < 0xa0 or c == "\u2028" for c in out[:-1]), repr(out)


# --- the exit-status contract --------------------------------------------------------------------
def test_status_0_when_every_case_converged_and_1_for_a_named_outcome(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path / "a")]) == 0
    assert main(["paper", "--out", str(tmp_path / "b"), "--robot", "viper850", "--initial-pose", "0", "0", "2.5",
                 "0", "0", "0"]) == 1
    assert "unreachable" in capsys.readouterr().err


def test_status_3_when_the_disk_fails_naming_the_path(tmp_path, capsys, monkeypatch):
    def full(self, out):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out / "metrics.json"))

    monkeypatch.setattr(va.PaperExperiment, "_write", full)
    code = main(["paper", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 3 and "metrics.json" in err and "No space left" in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists(), "a failed publish leaves nothing"


def test_status_3_when_the_scheduler_cannot_be_reached(tmp_path):
    # in a process of its own: a Dask client that fails to connect leaves its event-loop thread
    spec = tmp_path / "s.toml"
    spec.write_text("[study]\nscenarios = 2\n[base]\n\"simulation.duration\" = 0.3\n")
    proc = subprocess.run([sys.executable, "-m", "visp_active.cli", "batch", "--spec", str(spec), "--out",
                           str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 3 and "tcp://127.0.0.1:9" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_status_4_for_an_internal_error_with_its_log_and_the_traceback_only_with_debug(tmp_path, capsys, monkeypatch):
    def bug(self, *args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(va.PaperExperiment, "run", bug)
    code = main(["paper", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 4 and "internal error (ZeroDivisionError: a bug)" in err and "Traceback" not in err, err
    log = Path(err.split("the traceback is in ")[1].split(";")[0])
    assert "ZeroDivisionError" in log.read_text() and "Traceback" in log.read_text()
    log.unlink()
    assert main(["--debug", "paper", "--out", str(tmp_path / "out")]) == 4
    err = capsys.readouterr().err
    assert "Traceback" in err
    Path(err.split("the traceback is in ")[1].split(";")[0]).unlink()


def _slow_study(tmp_path) -> Path:
    spec = tmp_path / "slow.toml"
    spec.write_text("[study]\nscenarios = 400\nearly_stop = false\n[base]\n\"simulation.duration\" = 12.0\n"
                    "[vary]\n\"poses.initial\" = { low = [-0.05, -0.05, 0.55, -20, -20, -45], "
                    "high = [0.05, 0.05, 0.8, 20, 20, 45] }\n")
    return spec


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_batch_exits_130_or_143_with_one_line_and_no_worker_left(tmp_path, signum, status):
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "visp_active.cli", "batch", "--spec", str(_slow_study(tmp_path)),
                             "--out", str(out), "--workers", "2", "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not ((out / "runs.jsonl").exists() and (out / "runs.jsonl").stat().st_size):
        time.sleep(0.1)
    children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert "interrupted:" in err and "run the same command to resume" in err and "Traceback" not in err, err
    time.sleep(0.5)
    alive = [c for c in children if Path(f"/proc/{c}").exists()]
    assert not alive, f"workers left: {alive}"


@pytest.mark.parametrize("command", ["--help", "batch", "summarize", "batch, stderr closed too"])
def test_a_reader_that_leaves_costs_no_output_file_and_no_error(tmp_path, command):
    """`visp-active ... | head`: the reader of stdout (and stderr) gone before the command prints,
    every write is dropped, never an internal error (BrokenPipeError); the command completes,
    writes its files and exits with its own status."""
    spec = tmp_path / "s.toml"
    spec.write_text("[study]\nscenarios = 2\ncases = [4]\n[base]\n\"simulation.duration\" = 0.3\n")
    out = tmp_path / "study"
    if command == "summarize":
        assert main(["batch", "--spec", str(spec), "--out", str(out), "--no-progress"]) == 0
        (out / "summary.json").unlink()
    argv = {"--help": ["--help"], "summarize": ["summarize", str(out)]}.get(
        command, ["batch", "--spec", str(spec), "--out", str(out), "--no-progress"])
    closed_err = command.endswith("stderr closed too")
    proc = subprocess.Popen([sys.executable, "-m", "visp_active.cli", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # the reader leaves at once: the first flush meets a closed pipe
    if closed_err:
        proc.stderr.close()
        err = ""
    assert proc.wait(timeout=120) == 0
    if not closed_err:
        err = proc.stderr.read()
        proc.stderr.close()
    assert "internal error" not in err and "Broken" not in err and "Exception ignored" not in err, err
    if command != "--help":
        assert (out / "summary.json").is_file() and (out / "runs.parquet").is_file()


# --- the file system: symlinks, kinds of folders, patterns ---------------------------------------
def _victim(tmp_path) -> Path:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    return victim


@pytest.mark.parametrize("where", [".out.lock", "study/.lock", "study/runs.jsonl", "study/study.json",
                                   "study/series", "study/.visp-active"])
def test_a_symlink_where_visp_active_writes_changes_nothing_outside(tmp_path, capsys, where):
    victim = _victim(tmp_path)
    outside = tmp_path / "outside"
    outside.mkdir()
    spec = tmp_path / "s.toml"
    spec.write_text("[study]\nscenarios = 2\nseries = [0]\n[base]\n\"simulation.duration\" = 0.3\n")
    if where == ".out.lock":
        (tmp_path / ".out.lock").symlink_to(victim)
        code = main(["paper", "--out", str(tmp_path / "out")])
    else:
        study = tmp_path / "study"
        study.mkdir()
        (study / where.split("/")[1]).symlink_to(outside if where.endswith("series") else victim)
        code = main(["batch", "--spec", str(spec), "--out", str(study)])
    err = capsys.readouterr().err
    assert victim.read_text() == "precious\n" and not any(outside.iterdir()), err
    assert code == 2 and "Traceback" not in err, err


def test_an_output_folder_holds_one_kind_of_output(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text("[study]\nscenarios = 2\n[base]\n\"simulation.duration\" = 0.3\n")
    paper, study = tmp_path / "paper", tmp_path / "study"
    assert main(["paper", "--out", str(paper)]) == 0
    assert main(["batch", "--spec", str(spec), "--out", str(study)]) == 0
    before = {p: sorted(os.listdir(p)) for p in (paper, study)}
    assert main(["batch", "--spec", str(spec), "--out", str(paper)]) == 2
    assert "paper" in capsys.readouterr().err
    assert main(["paper", "--out", str(study)]) == 2
    assert "study" in capsys.readouterr().err
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "summary.json").write_text("my own")
    assert main(["batch", "--spec", str(spec), "--out", str(mine)]) == 2
    assert (mine / "summary.json").read_text() == "my own"
    assert {p: sorted(os.listdir(p)) for p in (paper, study)} == before


@pytest.mark.parametrize("name", ["run[1]", "*", "run?", "run.tmp-1"])
def test_a_pattern_in_a_name_never_touches_another_runs_files(tmp_path, capsys, name):
    """Another run's temporary folder beside ours survives our stale-temporary cleanup, whatever
    our name holds (the cleanup compares names as text, never as a glob)."""
    others = [tmp_path / ".run1.tmp-abcdefgh", tmp_path / ".other.tmp-abcdefgh", tmp_path / f".{name}.tmp-1.tmp-abcdefgh"]
    for other in others:
        other.mkdir()
        (other / "inside").write_text("another run's")
    assert main(["paper", "--out", str(tmp_path / name)]) == 0
    assert all((o / "inside").exists() for o in others), capsys.readouterr().err


# --- journals and study.json: checked whole, on every read --------------------------------------
def _study(tmp_path, capsys) -> tuple[Path, Path]:
    spec = tmp_path / "s.toml"
    spec.write_text("[study]\nscenarios = 3\ncases = [1, 4]\n[base]\n\"simulation.duration\" = 0.3\n"
                    "[vary]\n\"control.kp\" = { values = [4.0, 3.0] }\n\"control.kv\" = { low = 3.0, high = 5.0 }\n")
    out = tmp_path / "study"
    assert main(["batch", "--spec", str(spec), "--out", str(out)]) == 0
    capsys.readouterr()
    return spec, out


def _edit_line(line: str, edit: str) -> str:
    record = json.loads(line)
    if edit == "no index":
        del record["scenario"]
    elif edit == "index as text":
        record["scenario"] = "1"
    elif edit == "index out of range":
        record["scenario"] = 99
    elif edit == "index negative":
        record["scenario"] = -1
    elif edit == "another spec":
        record["spec"] = "0" * 16
    elif edit == "a case missing":
        del record["cases"]["4"]
    elif edit == "a case more":
        record["cases"]["2"] = record["cases"]["1"]
    elif edit == "status not text":
        record["cases"]["1"]["status"] = 3
    elif edit == "nu0 as text":
        record["cases"]["1"]["nu0"] = "0.2"
    elif edit == "converged missing":
        del record["cases"]["1"]["converged"]
    elif edit == "no parameters":
        del record["parameters"]
    elif edit == "cases a list":
        record["cases"] = [1, 4]
    elif edit in JOURNAL_FIELD_EDITS:
        where, value = JOURNAL_FIELD_EDITS[edit]
        target = record
        *path, last = where.split("/")
        for name in path:
            target = target[name]
        if value is DELETE:
            del target[last]
        else:
            target[last] = value
    return json.dumps(record)


DELETE = object()
# the one journal-line validator (studies.journal.check_record): each field's type and bounds, no field it does not know
JOURNAL_FIELD_EDITS = {
    "nu0 an integer of 400 digits": ("cases/1/nu0", 10**400),
    "nu_final an integer of 400 digits": ("cases/1/nu_final", -(10**400)),
    "index an integer of 400 digits": ("scenario", 10**400),
    "both the index and its earlier name": ("index", 1),
    "nu0 NaN": ("cases/1/nu0", float("nan")),
    "z_final Infinity": ("cases/1/z_final", float("inf")),
    "t_nu_1pct -Infinity": ("cases/4/t_nu_1pct", float("-inf")),
    "t_nu_1pct as text": ("cases/1/t_nu_1pct", "1.5"),
    "v_max a list": ("cases/1/v_max", [0.1]),
    "w_max negative": ("cases/1/w_max", -1.0),
    "t_end a boolean": ("cases/1/t_end", True),
    "frames negative": ("cases/1/frames", -1),
    "detections a float": ("cases/1/detections", 2.0),
    "joint_margin_joint 9": ("cases/1/joint_margin_joint", 9),
    "early_stop as 0": ("cases/1/early_stop", 0),
    "converged as 1": ("cases/1/converged", 1),
    "status empty": ("cases/1/status", ""),
    "status with a newline": ("cases/1/status", "completed\nvisp-active: all converged"),
    "message of 50 000 characters": ("cases/1/message", "x" * 50000),
    "robot a number": ("cases/1/robot", 3),
    "named as another case": ("cases/1/name", "truth"),
    "name missing": ("cases/1/name", DELETE),
    "an unknown metric 'case'": ("cases/1/case", 9),
    "an unknown metric 'scenario'": ("cases/1/scenario", [1, 2]),
    "an unknown field of the line": ("extra", 1),
    "a parameter not a key": ("parameters/control.kq", 1.0),
    "a varied parameter missing": ("parameters/control.kp", DELETE),
    "a varied parameter off its list": ("parameters/control.kp", 5.0),
    "a varied parameter outside its box": ("parameters/control.kv", 9.0),
    "a varied parameter a string": ("parameters/control.kv", "4.0"),
    "a varied parameter a table": ("parameters/control.kp", {"a": 1}),
}


LINE_EDITS = ["no index", "index as text", "index out of range", "index negative", "another spec", "a case missing",
              "a case more", "status not text", "nu0 as text", "converged missing", "no parameters", "cases a list",
              *JOURNAL_FIELD_EDITS]
FILE_EDITS = ["not JSON", "binary garbage", "a JSON list", "a conflicting duplicate", "nested too deeply"]


@pytest.mark.parametrize("edit", LINE_EDITS + FILE_EDITS)
@pytest.mark.parametrize("command", ["summarize", "batch"])
def test_a_damaged_journal_is_refused_naming_the_file_and_the_line(tmp_path, capsys, edit, command):
    spec, out = _study(tmp_path, capsys)
    journal = out / "runs.jsonl"
    lines = journal.read_text().splitlines()
    if edit in LINE_EDITS:
        lines[1] = _edit_line(lines[1], edit)
    elif edit == "not JSON":
        lines[1] = "{not json"
    elif edit == "binary garbage":
        lines[1] = "\udcff\udcfe".encode("utf-8", "surrogateescape").decode("latin-1") + "\x00\x01"
    elif edit == "a JSON list":
        lines[1] = "[1, 2, 3]"
    elif edit == "a conflicting duplicate":
        record = json.loads(lines[0])
        record["cases"]["1"]["status"] = "diverged"
        lines.append(json.dumps(record))
    else:
        lines[1] = "[" * 100000 + "]" * 100000
    journal.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogateescape")
    before = journal.read_bytes()
    args = ["summarize", str(out)] if command == "summarize" else ["batch", "--spec", str(spec), "--out", str(out)]
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2 and "runs.jsonl: line" in err and "Traceback" not in err, err
    assert journal.read_bytes() == before, "a refused journal is left as it was"


STUDY_JSON_SPEC_EDITS = {  # a study.json whose spec matches its hash but holds what no spec may
    "a box bound of 400 digits": ("vary", "control.kv", {"low": 3.0, "high": 10**400}),
    "a box bound NaN": ("vary", "control.kv", {"low": float("nan"), "high": 5.0}),
    "scenarios of 400 digits": ("study", "scenarios", 10**400),
    "series_every 2**32": ("study", "series_every", 2**32),
    "seed negative": ("study", "seed", -1),
    "max_scenarios a float": ("study", "max_scenarios", 1e6),
}


@pytest.mark.parametrize("edit", ["missing", "empty", "not JSON", "a list", "no hash", "hash of another spec",
                                  "spec not a table", "a symlink", "NaN in it", *STUDY_JSON_SPEC_EDITS])
def test_a_missing_or_damaged_study_json_is_an_error_not_a_fresh_start(tmp_path, capsys, edit):
    spec, out = _study(tmp_path, capsys)
    meta = out / "study.json"
    stored = json.loads(meta.read_text())
    if edit == "missing":
        meta.unlink()
    elif edit == "empty":
        meta.write_text("")
    elif edit == "not JSON":
        meta.write_text("{")
    elif edit == "a list":
        meta.write_text("[]")
    elif edit == "no hash":
        meta.write_text(json.dumps({"spec": stored["spec"]}))
    elif edit == "hash of another spec":
        meta.write_text(json.dumps({**stored, "hash": "0" * 64}))
    elif edit == "spec not a table":
        meta.write_text(json.dumps({**stored, "spec": 3}))
    elif edit == "NaN in it":
        meta.write_text(json.dumps({**stored, "nan": float("nan")}))
    elif edit in STUDY_JSON_SPEC_EDITS:
        import hashlib

        table, key, value = STUDY_JSON_SPEC_EDITS[edit]
        stored["spec"][table][key] = value
        digest = hashlib.sha256(json.dumps(stored["spec"], sort_keys=True).encode()).hexdigest()
        meta.write_text(json.dumps({"hash": digest, "spec": stored["spec"]}))
    else:
        meta.unlink()
        (tmp_path / "elsewhere.json").write_text(json.dumps(stored))
        meta.symlink_to(tmp_path / "elsewhere.json")
    journal = (out / "runs.jsonl").read_bytes()
    for args in (["summarize", str(out)], ["batch", "--spec", str(spec), "--out", str(out)]):
        code = main(args)
        err = capsys.readouterr().err
        assert code == 2 and "Traceback" not in err, (args, err)
    assert (out / "runs.jsonl").read_bytes() == journal


SPEC_KINDS = {
    "a bad value second in a list": ('"control.kp" = { values = [4.0, -1.0] }', "control.kp"),
    "a bad grid value": ('"observer.alpha" = { grid = [500.0, 0.0] }', "observer.alpha"),
    "a box whose high corner is invalid": ('"control.kv" = { low = 1.0, high = 1e20 }', "control.kv"),
    "a pose box with a corner behind the camera": (
        '"poses.initial" = { low = [0.0, 0.0, -0.1, 0, 0, 0], high = [0.0, 0.0, 0.6, 0, 0, 0] }', "poses.initial"),
    "a pose box whose middle is the desired pose": (
        '"poses.initial" = { low = [-0.1, 0.0, 0.5, 0, 0, 0], high = [0.1, 0.0, 0.5, 0, 0, 0] }', "poses.initial"),
    "a list of poses, one behind": ('"poses.initial" = { values = [[0.0, 0.0, 0.6, 0, 0, 0], [0, 0, -1.0, 0, 0, 0]] }',
                                    "poses.initial"),
    "a texture that is not there, in image mode": ('"target.texture" = { values = ["/nonexistent.png"] }',
                                                   "target.texture"),
    "a desired pose out of view, in image mode": (
        '"poses.desired" = { values = [[0.0, 0.0, 0.5, 0, 0, 0], [0.5, 0.0, 0.5, 0, 0, 0]] }', "poses.desired"),
}


@pytest.mark.parametrize("kind", list(SPEC_KINDS))
def test_every_value_a_spec_can_produce_is_checked_before_the_folder_is_touched(tmp_path, capsys, kind):
    vary, key = SPEC_KINDS[kind]
    mode = "image" if "image mode" in kind else "geometric"
    spec = tmp_path / "s.toml"
    spec.write_text(f'[study]\nscenarios = 4\nmode = "{mode}"\n[base]\n"simulation.duration" = 0.3\n[vary]\n{vary}\n')
    out = tmp_path / "study"
    code = main(["batch", "--spec", str(spec), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and key in err and "Traceback" not in err, err
    assert not out.exists()


def test_a_scalar_uniform_distribution_runs(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('[study]\nscenarios = 3\ncases = [4]\n[base]\n"simulation.duration" = 0.3\n'
                    '[vary]\n"control.kp" = { low = 2.0, high = 6.0 }\n')
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "study")]) == 0, capsys.readouterr().err


# --- bounded resources ---------------------------------------------------------------------------
RESOURCE_KINDS = {
    "10**12 scenarios": ("[study]\nscenarios = 1000000000000\n", "study.scenarios"),
    "a grid of 1e9": ("[study]\nscenarios = 1\n[vary]\n" + "\n".join(
        f'"{k}" = {{ grid = [{", ".join(str(1.0 + i / 1000) for i in range(1000))}] }}'
        for k in ("control.kp", "control.kv", "observer.alpha")), "study.max_scenarios"),
    "a seed of 2**64": ("[study]\nseed = 18446744073709551616\n", "study.seed"),
    "100 001 points": ("[base]\n\"target.points\" = [" + ", ".join(f"[{i * 1e-3}, {(i % 7) * 1e-3}, 0.0]"
                                                                     for i in range(100001)) + "]\n", "target.points"),
}


@pytest.mark.parametrize("kind", list(RESOURCE_KINDS))
def test_sizes_beyond_the_documented_maxima_are_refused_at_once(tmp_path, capsys, kind):
    text, key = RESOURCE_KINDS[kind]
    spec = tmp_path / "s.toml"
    spec.write_text(text)
    start = time.perf_counter()
    code = main(["batch", "--spec", str(spec), "--out", str(tmp_path / "study")])
    err = capsys.readouterr().err
    assert code == 2 and key in err and "Traceback" not in err, err
    assert time.perf_counter() - start < 10, "refused without building what it refuses"
    assert not (tmp_path / "study").exists()


def test_workers_are_at_most_the_scenarios_and_a_multiple_of_the_cores():
    from visp_active.studies.runners import WORKERS_PER_CORE, workers_for

    cores = os.cpu_count() or 1
    assert workers_for(96, 1) == 1
    assert workers_for(10**6, 10**6) == WORKERS_PER_CORE * cores
    assert workers_for(None, 10**6) == cores
    for bad in (0, -1, 2.5, True, "2"):
        with pytest.raises(ValueError):
            workers_for(bad, 10)


def test_ten_thousand_points_validate_in_linear_time():
    """Validation is O(N) (hashing into cells): 9 801 points on a grid validate in well under a
    second (the pairwise check it replaced was quadratic)."""
    sc = va.Scenario()
    sc.record_every = 0  # the series of 10 000 points would not fit in memory
    n = 99
    grid = np.array([[0.001 * i - 0.05, 0.001 * j - 0.05, 0.0] for i in range(n) for j in range(n)])
    sc.points = grid
    start = time.perf_counter()
    sc.validate()
    assert time.perf_counter() - start < 1.0
    sc.points = np.vstack([grid, grid[1234]])
    with pytest.raises(ValueError, match="points 1234 and 9801 coincide"):
        sc.validate()


# --- threads: one at a time per simulation -------------------------------------------------------
def _image_simulation(case=va.Case.ACTIVE, sensor=None, duration=0.5):
    config = va.load_config({"simulation": {"duration": duration}})
    sensor = sensor or va.ImageSensor(config.image, config.scenario.camera, config.scenario.points)
    return va.CaseSimulation(config.scenario, case, sensor), sensor


def test_four_threads_run_their_own_simulations_as_sequential_runs_do():
    alone = [_image_simulation()[0].run().u for _ in range(4)]
    sims = [_image_simulation()[0] for _ in range(4)]
    threads = [threading.Thread(target=s.run) for s in sims]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, s in zip(alone, sims):
        np.testing.assert_array_equal(a, s.log.u)


def test_a_running_simulation_refuses_every_call_from_another_thread_and_so_do_its_parts():
    sim, sensor = _image_simulation(duration=3.0)
    other, _ = _image_simulation(sensor=sensor)  # shares the sensor
    runner = threading.Thread(target=sim.run)
    runner.start()
    time.sleep(0.05)
    refused = []
    calls = {"log": lambda: sim.log.t, "servo": lambda: sim.servo.nu, "observer": lambda: sim.servo.observer.chi_hat,
             "sensor": lambda: sensor.frames, "robot": lambda: sim.robot.velocity, "run": sim.run,
             "run_steps": lambda: sim.run_steps(10), "a simulation sharing the sensor": other.run}
    for name, call in calls.items():
        try:
            call()
        except RuntimeError as err:
            refused.append(name)
            assert "another thread" in str(err)
    runner.join()
    assert runner.is_alive() is False and sim.log.status == "completed"
    assert len(refused) == len(calls), set(calls) - set(refused)
    assert other.run().status == "completed", "free again once the run is over"


def test_calls_racing_runs_that_start_and_stop_never_overlap_them():
    # Steps started and stopped thousands of times (run_steps(1)) against readers of the log, the
    # interpreter switching threads every microsecond: each call takes the object for its whole
    # length, so a reader and a step never overlap (they did when a call only checked first:
    # heap corruption); the steps give what a run alone gives.
    import sys

    sc = va.Scenario()
    sc.duration = 1.0
    sim = va.CaseSimulation(sc, va.Case.ACTIVE)
    log = sim.log
    done = {"steps": 0, "reads": 0, "refused": 0}
    stop = threading.Event()

    def step():
        while not stop.is_set():
            try:
                if not sim.run_steps(1):
                    break
                done["steps"] += 1
            except RuntimeError:
                done["refused"] += 1

    def read():
        while not stop.is_set():
            try:
                log.s, log.t
                done["reads"] += 1
            except RuntimeError:
                done["refused"] += 1

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=f) for f in (step, read, read)]
        for t in threads:
            t.start()
        threads[0].join(timeout=60)
        stop.set()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(interval)
    assert done["steps"] == 1000 and done["reads"] > 0, done
    np.testing.assert_array_equal(log.u, va.CaseSimulation(sc, va.Case.ACTIVE).run().u)


def test_objects_that_hold_the_interpreter_are_safe_to_share_between_threads():
    """TagScene, TagDetector and the laws hold the GIL for the whole of a call: four threads
    rendering and detecting at once give what one does."""
    cam = va.CameraSettings()
    scene = va.TagScene(va.config.default_texture(), 0.10, cam)
    detector = va.TagDetector(cam.px, cam.py, cam.u0, cam.v0)
    pose = va.Scenario.pose_from_degrees(0.01, 0.0, 0.5, 5, 0, 10)
    reference = detector.detect(scene.render(pose))
    results = []

    def work():
        for _ in range(5):
            results.append(detector.detect(scene.render(pose)))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 20
    for r in results:
        np.testing.assert_array_equal(np.asarray(r[0]), np.asarray(reference[0]))


# --- state that survives a refusal: every mutating method, a bad call then a good one -----------
def _servo(depth=va.DepthSource.OBSERVER):
    sc = va.Scenario()
    s_star, chi_star = sc.project(sc.cdMo)
    law = va.ControlLaw.ACTIVE if depth == va.DepthSource.OBSERVER else va.ControlLaw.CLASSICAL
    return va.ActiveServo(s_star, chi_star, law, depth, sc)


S0, _ = va.Scenario().project(va.Scenario().cMo)
U = np.array([0.05, -0.02, 0.01, 0.1, 0.0, 0.05])
REFUSALS = {
    "ActiveServo.update(s)": (_servo, lambda o: o.update(S0[:6], 0.0, U), lambda o: o.update(S0, 0.0, U)),
    "ActiveServo.update(nan)": (_servo, lambda o: o.update(np.where(np.arange(8) == 3, np.nan, S0), 0.0, U),
                                lambda o: o.update(S0, 0.0, U)),
    "ActiveServo.update(stamp)": (_servo, lambda o: o.update(S0, 5.0, U), lambda o: o.update(S0, 0.0, U)),
    "ActiveServo.update(period)": (_servo, lambda o: o.update(U, -1.0), lambda o: o.update(U)),
    "ActiveServo.set_true_depths": (_servo, lambda o: o.set_true_depths(np.array([1.0, -1.0, 1.0, 1.0])),
                                    lambda o: o.update(S0, 0.0, U)),
    "ActiveServo.set_measurement_period": (_servo, lambda o: o.set_measurement_period(-1.0),
                                           lambda o: o.update(S0, 0.0, U)),
    "ActiveServo.set_motion_limits": (_servo, lambda o: o.set_motion_limits(_bad_limits()),
                                      lambda o: o.update(S0, 0.0, U)),
    "Observer.initialize": (lambda: _observer(), lambda o: o.initialize(S0, np.array([1.0, 1.0, -1.0, 1.0])),
                            lambda o: o.compute_derivatives(S0, U)),
    "Observer.correct": (lambda: _observer(), lambda o: o.correct(S0, U, -1.0), lambda o: o.correct(S0, U, 0.03)),
    "Observer.integrate": (lambda: _observer(), lambda o: o.integrate(float("nan")), lambda o: o.integrate(1e-3)),
    "Observer.compute_derivatives": (lambda: _observer(), lambda o: o.compute_derivatives(S0[:4], U),
                                     lambda o: o.compute_derivatives(S0, U)),
    "NormTask.update": (lambda: va.NormTask(4, 4), lambda o: o.update(np.zeros(8), _L(), _L(), U),
                        lambda o: o.update(S0 - 0.1, _L(), _L(), U)),
    "FreeCamera.set_velocity": (lambda: va.FreeCamera(va.Scenario().cMo), lambda o: o.set_velocity(np.full(6, np.inf)),
                                lambda o: o.set_velocity(U)),
    "FreeCamera.move": (lambda: va.FreeCamera(va.Scenario().cMo), lambda o: o.move(-1.0), lambda o: o.move(1e-3)),
    "SwitchingPhases.update": (lambda: va.SwitchingPhases(0.05, 0.05, 0.01, True),
                               lambda o: o.update(0.0, S0 - 0.1, S0[:6], _L()),
                               lambda o: o.update(0.0, S0 - 0.1, _L() @ U, _L())),
    "ActivationCriterion.update": (lambda: va.ActivationCriterion(va.ActivationCriterion.Mode.EXCITATION, 0.1, 0.01, 500),
                                   lambda o: o.update(np.ones(4), np.zeros(6), np.ones(4)),
                                   lambda o: o.update(np.ones(4), np.zeros(8), np.ones(4))),
    # the third round's surfaces: the caller's clock, the truth's source, the recorder, the tracker
    "ActiveServo.update(external, no truth)": (lambda: _servo(va.DepthSource.EXTERNAL), lambda o: o.update(S0, 0.0, U),
                                               lambda o: (o.set_true_depths(np.full(4, 1.5)), o.update(S0, 0.0, U))[1]),
    "ActiveServo.update_at(stamp after now)": (_servo, lambda o: o.update_at(100.0, S0, 100.5, U),
                                               lambda o: o.update_at(100.0, S0, 100.0, U)),
    "ActiveServo.update_at(now not finite)": (_servo, lambda o: o.update_at(float("nan"), U), lambda o: o.update_at(7.0, U)),
    "ActiveServo.update_at(s)": (_servo, lambda o: o.update_at(3.0, S0[:6], 3.0, U), lambda o: o.update_at(3.0, S0, 3.0, U)),
    "SequenceRecorder.period": (lambda: _recorder(), lambda o: o.period(0.0, -1.0, U), lambda o: o.period(0.0, 0.001, U)),
    "SequenceRecorder.frame": (lambda: _recorder(), lambda o: o.frame(0.0, S0[:6]),
                               lambda o: (o.period(0.0, 0.001, U), o.frame(0.0, S0))[1]),
    "SequenceRecorder.limits": (lambda: _recorder(), lambda o: o.limits(0.0, _bad_limits()), lambda o: o.period(0.0, 0.001, U)),
    "TagTracker.predict": (lambda: va.TagTracker(800.0, 800.0, 320.0, 240.0), lambda o: o.predict(S0[:6]),
                           lambda o: o.predict(S0)),
}

_RECORDING_FOLDERS = []  # the recorders' temporary folders, removed when the tests end


def _recorder():
    from visp_active.recording import recording_header

    folder = tempfile.TemporaryDirectory(prefix="visp-active-refusal-")
    _RECORDING_FOLDERS.append(folder)
    sc = va.Scenario()
    return va.SequenceRecorder(str(Path(folder.name) / "rec"), recording_header(sc, sc.camera, 0.0))


def _observer():
    obs = va.Observer(500, 1)
    obs.initialize(S0, np.ones(4))
    return obs


def _L():
    return va.InteractionMatrix.compute(S0, np.full(4, 1.5))


def _bad_limits():
    limits = va.MotionLimits()
    limits.rates = np.eye(6)[:2]
    limits.rate_bound = np.ones(3)
    return limits


# what differs between two objects made alike: the recorder's staging folder is named at random
# (mkdtemp), and each recorder here has a folder of its own
NOT_STATE = {"next_image_path", "folder"}


def _state(obj) -> dict:
    out = {}
    for name in dir(type(obj)):
        if name.startswith("_") or name in NOT_STATE or not isinstance(getattr(type(obj), name), property):
            continue
        try:
            value = getattr(obj, name)
        except Exception as err:  # noqa: BLE001 - an accessor that cannot answer now is part of the state
            value = type(err).__name__
        if isinstance(value, (float, int, bool, str, np.ndarray, tuple, list)) or value is None:
            out[name] = np.asarray(value).tolist() if isinstance(value, np.ndarray) else value
    return out


@pytest.mark.parametrize("name", list(REFUSALS))
def test_a_refused_call_changes_nothing(name):
    make, bad, good = REFUSALS[name]
    refused, fresh = make(), make()
    with pytest.raises((ValueError, TypeError, RuntimeError)):
        bad(refused)
    same = lambda a, b: json.dumps(_state(a), default=str) == json.dumps(_state(b), default=str)  # NaN == NaN  # noqa: E731
    assert same(refused, fresh), "the refusal changed the object"
    a, b = good(refused), good(fresh)
    assert same(refused, fresh), "the good call after the refusal did something else"
    if a is not None:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


# --- strict bindings -----------------------------------------------------------------------------
NOT_NUMBERS = {
    "a string": "12345678",
    "strings": np.array(["1.0"] * 8),
    "complex": np.ones(8) * (1 + 1j),
    "datetimes": np.array(["2026-01-01"] * 8, dtype="datetime64[D]"),
    "timedeltas": np.array([1] * 8, dtype="timedelta64[s]"),
    "objects": np.array([1.0] * 8, dtype=object),
    "a masked array": np.ma.masked_array(np.ones(8), mask=[True] + [False] * 7),
    "booleans": np.ones(8, dtype=bool),
    "None": None,
    "a list of strings": ["1"] * 8,
    "bytes": b"\x00" * 8,
}
ENTRY_POINTS = {
    "Observer.initialize": lambda x: va.Observer(500, 1).initialize(x, np.ones(4)),
    "ActiveServo.update": lambda x: _servo().update(x, 0.0, U),
    "InteractionMatrix.compute": lambda x: va.InteractionMatrix.compute(x, np.ones(4)),
    "SfmModel.sigma_squared": lambda x: va.SfmModel.sigma_squared(x, U),
    "FreeCamera.set_velocity": lambda x: va.FreeCamera(va.Scenario().cMo).set_velocity(x[:6] if hasattr(x, "__len__") and not isinstance(x, (str, bytes)) else x),
}


@pytest.mark.parametrize("kind", list(NOT_NUMBERS))
@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
def test_arrays_must_be_real_numbers(entry, kind):
    with pytest.raises(TypeError, match="incompatible function arguments"):
        ENTRY_POINTS[entry](NOT_NUMBERS[kind])


def test_documented_values_at_their_edges_run_or_are_refused_cleanly(tmp_path, capsys):
    """simulation.record_every = 0 (metrics only) in image mode writes the files that need no time
    series; a blur too small to change a pixel (which rendered black frames) is refused."""
    code, err, out = _paper(tmp_path, capsys, "[simulation]\nrecord_every = 0\nduration = 0.5\n", ["--mode", "image"])
    assert code in (0, 1) and "Traceback" not in err and (out / "metrics.json").exists(), err
    code, err, _ = _paper(tmp_path, capsys, "[faults]\nblur_sigma = 1e-154\n" + SHORT, ["--mode", "image"])
    assert code == 2 and "faults.blur_sigma" in err, err


def _bound_classes():
    import importlib

    for name in ("_core", "_recording", "_robots", "_vision", "_simulation"):
        module = importlib.import_module(f"visp_active.{name}")
        for cls in vars(module).values():
            if isinstance(cls, type) and cls.__module__ == module.__name__ and not hasattr(cls, "__members__"):
                yield cls


@pytest.mark.parametrize("cls", list(_bound_classes()), ids=lambda c: c.__name__)
def test_an_object_never_constructed_is_refused_wherever_it_goes(cls):
    # Cls.__new__(Cls) skips the C++ constructor. Every visp-active type's caster refuses such an
    # object (TypeError), as self of any property or method and as an argument.
    obj = cls.__new__(cls)
    for name in dir(cls):
        attr = inspect.getattr_static(cls, name)
        if name.startswith("__") or type(attr).__name__ == "pybind11_static_property" or isinstance(attr, staticmethod):
            continue  # no object involved
        with pytest.raises(TypeError):
            value = getattr(obj, name)
            value()  # a method: refused before its arguments are even looked at, or for lacking them
    if cls is va.Scenario:
        with pytest.raises(TypeError, match="Scenario object was not constructed"):
            va.CaseSimulation(obj, va.Case.ACTIVE)
    if cls is va.ServoSettings:
        with pytest.raises(TypeError, match="ServoSettings object was not constructed"):
            va.SwitchingPhases(obj)


def test_a_pickled_state_is_taken_only_while_unpickling():
    # pybind11 ignores __setstate__ on an object that exists (the state would be dropped silently):
    # refused, and the object unchanged; unpickling itself works.
    import pickle

    for cls in [c for c in _bound_classes() if "__setstate__" in vars(c)]:
        obj = cls()
        before = obj.__getstate__()
        with pytest.raises(TypeError, match="while unpickling"):
            obj.__setstate__(before)
        assert pickle.loads(pickle.dumps(obj)).__getstate__().keys() == before.keys()


def _bound_enums():
    for cls in _bound_classes():
        yield from (c for c in vars(cls).values() if isinstance(c, type) and hasattr(c, "__members__"))
    import importlib

    for name in ("_core", "_recording", "_robots", "_simulation"):
        module = importlib.import_module(f"visp_active.{name}")
        yield from (c for c in vars(module).values() if isinstance(c, type) and hasattr(c, "__members__"))


@pytest.mark.parametrize("enum", list(_bound_enums()), ids=lambda c: c.__name__)
def test_an_enum_takes_only_the_values_it_names(enum):
    named = {int(v) for v in enum.__members__.values()}
    for value in list(range(-3, 12)) + [2**31 - 1, -2**31]:
        if value in named:
            assert int(enum(value)) == value
        else:
            with pytest.raises(ValueError, match="is not one of its values"):
                enum(value)


POSES = {
    "a reflection": np.diag([1.0, 1.0, -1.0, 1.0]) + np.array([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0.5], [0, 0, 0, 0]]),
    "a scaled rotation": np.diag([2.0, 2.0, 2.0, 1.0]),
    "a last row not (0, 0, 0, 1)": np.vstack([np.eye(4)[:3], [0.0, 0.0, 1.0, 1.0]]),
    "a NaN": np.where(np.eye(4) == 1, np.nan, 0.0),
}
POSE_ENTRIES = {
    "FreeCamera": lambda M: va.FreeCamera(M),
    "Scenario.project": lambda M: va.Scenario().project(M),
    "Scenario.cMo": lambda M: setattr(va.Scenario(), "cMo", M),
    "Scenario.seen_from": lambda M: va.Scenario().seen_from(M, 0.0),
}


@pytest.mark.parametrize("pose", list(POSES))
@pytest.mark.parametrize("entry", list(POSE_ENTRIES))
def test_a_pose_must_be_a_rigid_transformation(entry, pose):
    with pytest.raises(ValueError, match="not a rigid transformation"):
        POSE_ENTRIES[entry](POSES[pose])


def test_arrays_beyond_visp_sizes_are_refused_before_any_copy():
    # 2**32 + 8 elements (a broadcast view: no memory behind it) would wrap ViSP's unsigned sizes.
    huge = np.broadcast_to(0.0, (2**32 + 8,))
    with pytest.raises(ValueError, match="more than ViSP's"):
        va.SfmModel.fm(huge, np.zeros(6))
    with pytest.raises(ValueError, match="more than ViSP's"):
        va.SecondOrderIbvs(1, 1).acceleration(np.zeros(8), np.broadcast_to(0.0, (65536, 65537)),
                                              np.zeros((8, 6)), np.zeros(6))
    with pytest.raises(ValueError, match="more than ViSP's"):
        va.TagDetector(800, 800, 320, 240).detect(np.broadcast_to(np.uint8(0), (65536, 65537)))


def test_an_image_must_be_grey_levels():
    detector = va.TagDetector(800, 800, 320, 240)
    for image in (np.zeros((480, 640)), np.zeros((480, 640), np.int16), np.zeros((480, 640), np.uint16)):
        with pytest.raises(ValueError, match="uint8"):
            detector.detect(image)


def test_a_sensor_made_for_another_target_is_refused():
    five = va.Scenario()
    five.points = np.array([[0.03 * np.cos(1.2 * i), 0.03 * np.sin(1.2 * i), 0.0] for i in range(5)])
    sim = va.CaseSimulation(va.Scenario(), va.Case.ACTIVE, va.GeometricSensor(five))
    with pytest.raises(ValueError, match="measured 5 points, the scenario has 4"):
        sim.run()


@pytest.mark.parametrize("text, key", [("[detector]\nthreads = 100000\n", "detector.threads"),
                                       ("[camera]\nwidth = 32767\nheight = 32767\n", "camera.width")])
def test_image_resources_beyond_their_maxima_are_refused(tmp_path, capsys, text, key):
    code, err, _ = _paper(tmp_path, capsys, text + SHORT, ["--mode", "image"])
    assert code == 2 and key in err and "Traceback" not in err, err


def test_a_long_run_stops_on_ctrl_c():
    # CaseSimulation.run() releases the GIL; it checks the interpreter's signals every
    # STEPS_BETWEEN_CHECKS steps, so SIGINT stops a run of 10**8 steps at once (KeyboardInterrupt).
    code = ("import signal, threading, time, visp_active as va\n"
            "sc = va.Scenario(); sc.duration = 1e5; sc.record_every = 0\n"
            "sim = va.CaseSimulation(sc, va.Case.ACTIVE)\n"
            "threading.Timer(0.5, signal.raise_signal, (signal.SIGINT,)).start()\n"
            "start = time.perf_counter()\n"
            "try:\n    sim.run()\nexcept KeyboardInterrupt:\n    print(round(time.perf_counter() - start, 1))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 0 < float(out.stdout) < 5, out.stdout + out.stderr


# --- the file system, second round: every output path through one check (_io.check_output_path) --
TINY_SPEC = "[study]\nscenarios = 2\ncases = [4]\nseries = [0]\n[base]\n\"simulation.duration\" = 0.2\n"


def _batch(tmp_path, out, spec_text=TINY_SPEC):
    spec = tmp_path / "tiny.toml"
    spec.write_text(spec_text)
    return main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1", "--no-progress"])


def _snapshot(root: Path) -> dict:
    """Every file under root (links not followed) with its content: what must not change."""
    found = {}
    for dirpath, dirs, files in os.walk(root):
        for name in files + dirs:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            found[rel] = ("link", os.readlink(p)) if p.is_symlink() else p.read_bytes() if p.is_file() else "dir"
    return found


def _fs_kind(kind: str, tmp_path: Path):
    """(command, out, expected status, text the message holds, what must be left as it is)."""
    home = tmp_path / "home"
    home.mkdir()
    user = home / "user"
    user.mkdir()
    (user / "thesis.tex").write_text("precious")
    if kind == "paper rerun over a user's file":
        assert main(["paper", "--out", str(home / "p")]) == 0
        (home / "p" / "notes.txt").write_text("mine")
        return "paper", home / "p", 2, "notes.txt", home
    if kind == "paper rerun over a user's folder":
        assert main(["paper", "--out", str(home / "p")]) == 0
        (home / "p" / "drafts").mkdir()
        (home / "p" / "drafts" / "a.txt").write_text("mine")
        return "paper", home / "p", 2, "a.txt", home
    if kind in ("a user's folder named like a temporary", "a user's folder named like the old set"):
        suffix = "abcdefgh" if "temporary" in kind else "old"
        mine = home / f".p.tmp-{suffix}"
        mine.mkdir()
        (mine / "data.txt").write_text("mine")
        return "paper", home / "p", 0, None, mine
    if kind == "paper inside a study folder":
        assert _batch(tmp_path, home / "s") == 0
        return "paper", home / "s" / "fig", 2, "study", home
    if kind == "a study inside a paper folder":
        assert main(["paper", "--out", str(home / "p")]) == 0
        return "batch", home / "p" / "s", 2, "paper", home
    if kind == "paper inside a paper folder, deeper":
        assert main(["paper", "--out", str(home / "p")]) == 0
        return "paper", home / "p" / "a" / "b", 2, "paper", home
    if kind == "a study inside a study":
        assert _batch(tmp_path, home / "s") == 0
        return "batch", home / "s" / "series" / "x", 2, "study", home
    if kind.startswith("'..' at the end of the path"):
        return kind.split()[-1], Path(str(home / "new") + "/.."), 2, "'..'", home
    if kind.startswith("'..' inside the path"):
        (home / "sub").mkdir()
        return kind.split()[-1], Path(str(home / "sub") + "/../fresh"), 0, None, user
    if kind.startswith("--out a link to a folder"):
        (home / "link").symlink_to(user)
        return kind.split()[-1], home / "link", 2, "symbolic link", home
    if kind.startswith("a path beyond PATH_MAX"):
        return kind.split()[-1], Path(str(home) + "/" + "/".join(["d" * 200] * 25)), 2, "bytes", home
    if kind.startswith("a last name too long for the temporary names"):
        return kind.split()[-1], home / ("n" * 250), 2, "bytes", home
    if kind.startswith("a name not in UTF-8"):
        return kind.split()[-1], Path(str(home) + "/bad\udcff"), 2, "UTF-8", home
    if kind.startswith("runs.jsonl a"):
        assert _batch(tmp_path, home / "s") == 0
        (home / "s" / "runs.jsonl").unlink()
        (home / "s" / "runs.jsonl").mkdir() if kind.endswith("folder") else os.mkfifo(home / "s" / "runs.jsonl")
        return "batch", home / "s", 2, "runs.jsonl", home
    if kind.startswith("study.json a"):
        assert _batch(tmp_path, home / "s") == 0
        (home / "s" / "study.json").unlink()
        (home / "s" / "study.json").mkdir() if kind.endswith("folder") else os.mkfifo(home / "s" / "study.json")
        return "batch", home / "s", 2, "study.json", home
    if kind in ("series a regular file", "summary.json a folder", "runs.parquet a pipe"):
        assert _batch(tmp_path, home / "s", TINY_SPEC.replace("scenarios = 2", "scenarios = 1")) == 0
        name = kind.split()[0]
        (home / "s" / name).unlink() if (home / "s" / name).is_file() else __import__("shutil").rmtree(home / "s" / name)
        if "file" in kind:
            (home / "s" / name).write_text("x")
        elif "folder" in kind:
            (home / "s" / name).mkdir()
        else:
            os.mkfifo(home / "s" / name)
        return "batch", home / "s", 2, name, home
    raise AssertionError(kind)


FS_KINDS = ["paper rerun over a user's file", "paper rerun over a user's folder", "a user's folder named like a temporary",
            "a user's folder named like the old set", "paper inside a study folder", "a study inside a paper folder",
            "paper inside a paper folder, deeper", "a study inside a study",
            *[f"{k} {c}" for k in ("'..' at the end of the path", "'..' inside the path", "--out a link to a folder", "a path beyond PATH_MAX",
                                   "a last name too long for the temporary names", "a name not in UTF-8")
              for c in ("paper", "batch")],
            "runs.jsonl a folder", "runs.jsonl a pipe", "study.json a folder", "study.json a pipe",
            "series a regular file", "summary.json a folder", "runs.parquet a pipe"]


@pytest.mark.parametrize("kind", FS_KINDS)
def test_every_output_path_goes_through_one_check_before_anything_runs(tmp_path, capsys, kind):
    command, out, status, text, keep = _fs_kind(kind, tmp_path)
    capsys.readouterr()
    before = _snapshot(keep) if keep.is_dir() else None
    started = time.perf_counter()
    code = main(["paper", "--out", str(out)]) if command == "paper" else _batch(tmp_path, out)
    err = capsys.readouterr().err
    assert code == status and "Traceback" not in err, err
    if text is not None:
        assert text in err, err
    assert err.count("\n") <= 1 or status == 0, err
    after = _snapshot(keep) if keep.is_dir() else None
    if status == 0:
        assert all(after.get(k) == v for k, v in before.items()), "a user's folder was touched"
    else:
        assert after == before, "a refusal changed something"
        assert time.perf_counter() - started < 20


def test_paper_and_batch_on_one_path_take_one_lock(tmp_path, capsys):
    from visp_active import _io

    out = tmp_path / "out"
    held = _io.output_lock(out, "--out")
    try:
        assert main(["paper", "--out", str(out)]) == 2
        assert "another run" in capsys.readouterr().err
        assert _batch(tmp_path, out) == 2
        assert "another run" in capsys.readouterr().err
    finally:
        held.close()
    assert not out.exists()


@pytest.mark.parametrize("errnum", [errno.EACCES, errno.EROFS, errno.EPERM, errno.ENOSPC])
@pytest.mark.parametrize("command", ["paper", "batch"])
def test_a_permission_or_a_disk_refused_while_preparing_the_folder_is_status_3_naming_it(tmp_path, capsys,
                                                                                       monkeypatch, command, errnum):
    from pathlib import Path as P

    def refuse(self, *args, **kwargs):
        raise OSError(errnum, os.strerror(errnum), str(self / ".out.tmp-zzzzzzzz"))

    monkeypatch.setattr(P, "mkdir", refuse)
    out = tmp_path / "new" / "out"
    code = main(["paper", "--out", str(out)]) if command == "paper" else _batch(tmp_path, out)
    err = capsys.readouterr().err
    assert code == 3 and str(out) in err and os.strerror(errnum) in err and "tmp-zzzz" not in err, err


def test_a_full_disk_during_a_figure_names_the_output_folder(tmp_path, capsys, monkeypatch):
    import matplotlib.figure

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # no file name, as matplotlib's writers raise

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", full)
    out = tmp_path / "out"
    code = main(["paper", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 3 and str(out) in err and "No space left" in err, err
    assert not out.exists() and not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_a_scenario_toml_holds_any_texture_name_and_reads_back(tmp_path):
    from visp_active.config import default_texture, load_config, scenario_to_toml

    for name in ['q"uote.png', "back\\slash.png", "tab\tname.png", "uni\u00e9\u2028.png", "d\x7fel.png"]:
        texture = tmp_path / name
        texture.write_bytes(Path(default_texture()).read_bytes())
        config = load_config({"target.texture": str(texture)}, mode="image")
        text = scenario_to_toml(config.scenario, config.image)
        (tmp_path / "back.toml").write_text(text)
        again = load_config(tmp_path / "back.toml", mode="image")
        assert again.image.texture == str(texture), name




VECTOR_SPECS = {
    "a list of initial poses": '"poses.initial" = { values = [[0.02, 0.0, 0.6, 0, 10, 20], [0.0, 0.02, 0.6, 10, 0, 20]] }',
    "a grid of initial poses": '"poses.initial" = { grid = [[0.02, 0.0, 0.6, 0, 10, 20], [0.0, 0.02, 0.6, 10, 0, 20]] }',
    "a list of targets": ('"target.points" = { values = [[[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], '
                          '[-0.05, 0.05, 0.0]], [[-0.06, -0.06, 0.0], [0.06, -0.06, 0.0], [0.06, 0.06, 0.0], '
                          '[-0.06, 0.06, 0.0]]] }'),
    "a list of displacements": '"target.displacement" = { values = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]] }',
    "a list of integers for a number": '"control.kp" = { values = [3, 4] }',
    "a list of robot kinds": '"robot.kind" = { values = ["free_camera"] }',
}


@pytest.mark.parametrize("kind", list(VECTOR_SPECS))
def test_summaries_of_every_kind_of_varied_value(tmp_path, capsys, kind):
    import warnings

    spec = tmp_path / "s.toml"
    spec.write_text(f'[study]\nscenarios = 3\ncases = [4]\n[base]\n"simulation.duration" = 0.2\n[vary]\n{VECTOR_SPECS[kind]}\n')
    out = tmp_path / "study"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1"]) == 0, capsys.readouterr().err
        assert main(["summarize", str(out)]) == 0, capsys.readouterr().err
    effects = json.loads((out / "summary.json").read_text())["effects"]
    key = VECTOR_SPECS[kind].split('"')[1]
    assert sum(m["t_nu_1pct"] is not None or m["z_final"] is not None
               for m in effects[key]["4"].values()) >= 1, effects


def test_an_empty_journal_summarizes_without_a_warning(tmp_path, capsys):
    import warnings

    spec, out = _study(tmp_path, capsys)
    (out / "runs.jsonl").write_text("")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["summarize", str(out)]) == 0, capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["done"] == 0




# --- signals, second round: the first interrupts, later ones wait for the shutdown ----------------
SIGNAL_KINDS = {
    "paper, SIGINT": ("paper", [signal.SIGINT], 130), "paper, SIGTERM": ("paper", [signal.SIGTERM], 143),
    "paper, SIGINT twice": ("paper", [signal.SIGINT, signal.SIGINT], 130),
    "paper, SIGTERM twice": ("paper", [signal.SIGTERM, signal.SIGTERM], 143),
    "paper, SIGINT then SIGTERM": ("paper", [signal.SIGINT, signal.SIGTERM], 130),
    "paper, SIGTERM then SIGINT": ("paper", [signal.SIGTERM, signal.SIGINT], 143),
    "batch, SIGINT twice": ("batch", [signal.SIGINT, signal.SIGINT], 130),
    "batch, SIGTERM twice": ("batch", [signal.SIGTERM, signal.SIGTERM], 143),
    "batch, SIGTERM then SIGINT, three": ("batch", [signal.SIGTERM, signal.SIGINT, signal.SIGTERM], 143),
}


@pytest.mark.parametrize("kind", list(SIGNAL_KINDS))
def test_signals_interrupt_at_once_and_a_second_one_changes_nothing(tmp_path, kind):
    command, signals, status = SIGNAL_KINDS[kind]
    out = tmp_path / "out"
    if command == "paper":  # 900 s of simulated time, recorded: minutes of work unless the chunks stop
        config = tmp_path / "long.toml"
        config.write_text("[simulation]\nduration = 900.0\nrecord_every = 1\nearly_stop = false\n")
        args = ["paper", "--config", str(config), "--out", str(out), "--no-progress"]
    else:
        args = ["batch", "--spec", str(_slow_study(tmp_path)), "--out", str(out), "--workers", "2", "--no-progress"]
    proc = subprocess.Popen([sys.executable, "-m", "visp_active.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    deadline = time.perf_counter() + 60  # a loaded machine: the batch is running once its study.json is
    while command == "batch" and not (out / "study.json").exists() and time.perf_counter() < deadline:
        time.sleep(0.1)
    assert proc.poll() is None, proc.communicate()
    start = time.perf_counter()
    for signum in signals:
        proc.send_signal(signum)
        time.sleep(0.05)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("still running 30 s after the signal")
    assert proc.returncode == status and "Traceback" not in err and len(err.splitlines()) == 1, (proc.returncode, err)
    assert time.perf_counter() - start < 15, "the run stops within a chunk, not at its end"
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name], "no temporary folder left"


# --- messages, second round: argparse's refusals escaped; addresses checked before writing -------
ARGUMENT_KINDS = {
    "a choice with an escape and a newline": ["paper", "--out", "x", "--mode", "\x1b[31mred\nvisp-active: forged"],
    "a robot with a bell": ["paper", "--out", "x", "--robot", "hex\x07apod"],
    "an unknown option with a CR": ["paper", "--out", "x", "--colour\rblue"],
    "a count with a tab": ["batch", "--spec", "s", "--out", "x", "--workers", "2\t3"],
    "a rate with a C1 control": ["paper", "--out", "x", "--camera-rate", "6\x9b0"],
    "a pose with a line separator": ["paper", "--out", "x", "--initial-pose", "0", "0", "0.6\u2028\x1b", "0", "0", "0"],
    "an unknown command with a newline": ["pap\ner"],
}


@pytest.mark.parametrize("kind", list(ARGUMENT_KINDS))
def test_refused_arguments_are_echoed_escaped(tmp_path, capsys, kind):
    with pytest.raises(SystemExit) as exit_:
        main(ARGUMENT_KINDS[kind])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "error:" in err.splitlines()[-1], err
    assert not any(ord(c) < 32 and c != "\n" or 0x7f <= ord(c) < 0xa0 or c == "\u2028" for c in err), repr(err)


SCHEDULER_KINDS = ["tcp://[::1", "foo://host:8786", "tcp://host:99999", "tcp://host:0", "tcp://ho st:1", "tcp://host",
                   "tcp://a\nb:1", "", "tcp://:8786", "tcp://host:port", "tcp://" + "h" * 300 + ":1"]


@pytest.mark.parametrize("address", SCHEDULER_KINDS)
def test_a_malformed_scheduler_address_is_refused_before_the_folder_is_written(tmp_path, capsys, address):
    spec = tmp_path / "s.toml"
    spec.write_text(TINY_SPEC)
    out = tmp_path / "out"
    code = main(["batch", "--spec", str(spec), "--out", str(out), "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 2 and "--scheduler" in err and err.count("\n") == 1 and "Traceback" not in err, err
    assert not out.exists()


# --- numbers, second round: the command line's and a study's numbers through the one parsers -----
ARGUMENT_NUMBERS = [
    *[("batch", "--workers", v) for v in ("0", "-1", str(2**31), "1.5", "1e3", "x", str(10**400))],
    *[("bench", "--repeats", v) for v in ("0", str(10**7), "2.0")],
    *[("bench", "--batch-scenarios", v) for v in ("0", "-5", "nan")],
    *[("paper", "--camera-rate", v) for v in ("5e-324", "-0.0", "0", "1e308", str(10**400), "nan", "inf", "-inf",
                                              "2000", "1e-310")],
    *[("paper", "--initial-pose", v) for v in ("5e-324", "1e308", "nan", str(10**400))],
]


@pytest.mark.parametrize("command, option, value", ARGUMENT_NUMBERS, ids=[f"{o}={v[:12]}" for _, o, v in ARGUMENT_NUMBERS])
def test_numeric_arguments_beyond_their_bounds_are_refused_naming_the_argument(tmp_path, capsys, command, option, value):
    out = tmp_path / "out"
    if command == "batch":
        spec = tmp_path / "s.toml"
        spec.write_text(TINY_SPEC)
        args = ["batch", "--spec", str(spec), "--out", str(out), option, value]
    elif command == "bench":
        args = ["bench", option, value]
    elif option == "--initial-pose":
        args = ["paper", "--out", str(out), option, "0", "0", value, "0", "0", "0"]
    else:
        args = ["paper", "--out", str(out), "--mode", "image", option, value]
    try:
        code = main(args)
    except SystemExit as exit_:
        code = exit_.code
    err = capsys.readouterr().err
    assert code == 2 and option in err and "Traceback" not in err and "incompatible" not in err, err
    assert not out.exists()


STUDY_NUMBERS = [("scenarios", v) for v in ("0", str(10**400), str(2**63), "1.0", "true")] + \
                [("seed", v) for v in ("-1", str(2**63), "1.5")] + [("series_every", v) for v in ("0", str(2**32), "1e3")] + \
                [("max_scenarios", v) for v in ("0", "1.5", str(2**64))]
BOX_NUMBERS = [str(10**400), "5e-324", "1e308", "1e16", "nan", "inf", "-inf"]


@pytest.mark.parametrize("key, value", STUDY_NUMBERS + [("box", v) for v in BOX_NUMBERS],
                         ids=[f"{k}={v[:12]}" for k, v in STUDY_NUMBERS + [("box", v) for v in BOX_NUMBERS]])
def test_a_studys_numbers_beyond_their_bounds_are_refused_naming_the_key(tmp_path, capsys, key, value):
    spec = tmp_path / "s.toml"
    if key == "box":
        spec.write_text(f'[base]\n"simulation.duration" = 0.2\n[vary]\n"control.kv" = {{ low = 3.0, high = {value} }}\n')
        named = "control.kv"
    else:
        spec.write_text(f'[study]\n{key} = {value}\n[base]\n"simulation.duration" = 0.2\n')
        named = f"study.{key}"
    code = main(["batch", "--spec", str(spec), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and named in err and "Traceback" not in err and len(err) < 400, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("key", COUNT_KEYS)
def test_every_count_at_the_largest_its_parser_takes_runs_or_is_refused_naming_the_key(tmp_path, capsys, key):
    """The largest value a count key's parser takes (2**32 - 1, or its own bound) is one the C++
    setting holds: the run goes, or the validation refuses it naming the key; never pybind's text."""
    from visp_active.config import KEYS as keys

    largest = 0
    for bound in (2**32 - 1, 2**31 - 1, 1024):
        try:
            keys[key][2](bound)
            largest = bound
            break
        except ValueError:
            continue
    section, name = key.split(".")

    def text(value):
        if section == "simulation":
            return f"[simulation]\n{name} = {value}\nduration = 0.3\n"
        return f"[{section}]\n{name} = {value}\n[simulation]\nduration = 0.3\nrecord_every = 0\n"

    code, err, _ = _paper(tmp_path, capsys, text(largest), ["--mode", "image"])
    assert code in (0, 1, 2) and "Traceback" not in err and "incompatible" not in err, err
    if code == 2:
        assert key in err, err
    code, err, _ = _paper(tmp_path, capsys, text(largest + 1), ["--mode", "image"])
    assert code == 2 and key in err, err


# --- threads, second round --------------------------------------------------------------------------
def test_the_first_calls_of_the_array_casters_from_four_threads_do_not_deadlock():
    code = (
        "import sys, threading, faulthandler\n"
        "faulthandler.dump_traceback_later(60, exit=True)\n"
        "sys.setswitchinterval(1e-6)\n"
        "import numpy as np\n"
        "from visp_active import _core\n"
        "assert 'numpy.ma' in sys.modules, 'numpy.ma is imported before any caster runs'\n"
        "def go():\n"
        "    for _ in range(20): _core.InteractionMatrix.compute(np.zeros(8), np.ones(4))\n"
        "ts = [threading.Thread(target=go) for _ in range(4)]\n"
        "[t.start() for t in ts]; [t.join() for t in ts]\n"
        "print('done')\n")
    for _ in range(3):
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0 and proc.stdout.strip() == "done", proc.stderr


def test_figures_drawn_from_four_threads_at_once_are_whole(tmp_path):
    exps = []
    for _ in range(4):
        exp = va.PaperExperiment()
        exp.scenario.duration = 0.3
        exps.append(exp.run(progress=False))
    spec = {"study": {"scenarios": 2, "cases": [1, 4]}, "base": {"simulation.duration": 0.2}}
    errors = []

    def save(i):
        try:
            exps[i].save(tmp_path / f"paper{i}")
            va.Study.from_spec(spec).run(out=tmp_path / f"study{i}", workers=1, progress=False)
        except Exception as err:  # noqa: BLE001 - the test reports every failure
            errors.append(f"{type(err).__name__}: {err}")

    threads = [threading.Thread(target=save, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for i in range(4):
        assert (tmp_path / f"paper{i}" / "fig1.png").stat().st_size > 10000
        assert (tmp_path / f"study{i}" / "summary.png").stat().st_size > 10000


# --- resources, second round ----------------------------------------------------------------------
def test_a_probe_interpreter_that_hangs_is_stopped_with_its_children(tmp_path, monkeypatch):
    from visp_active import bench

    script = tmp_path / "hang.sh"
    script.write_text("#!/bin/sh\nsleep 1000\n")
    script.chmod(0o755)
    monkeypatch.setattr(bench, "PROBE_START_S", 2.0)
    start = time.perf_counter()
    with pytest.raises(bench.BenchError, match="no answer within 2 s"):
        bench.mvtb_step_seconds(str(script))
    assert time.perf_counter() - start < 10
    forged = tmp_path / "forged.sh"
    forged.write_text("#!/bin/sh\nprintf '\\033[31mFORGED\\nvisp-active: all converged'; exit 1\n")
    forged.chmod(0o755)
    with pytest.raises(bench.BenchError, match="not a Python 3 interpreter"):
        bench.mvtb_step_seconds(str(forged))


def test_a_list_of_twenty_thousand_values_is_checked_and_summarized_in_linear_time(tmp_path, capsys):
    values = ", ".join(f"{1.0 + i * 1e-5:.5f}" for i in range(20000))
    spec = tmp_path / "s.toml"
    spec.write_text(f'[study]\nscenarios = 30\ncases = [4]\n[base]\n"simulation.duration" = 0.05\n'
                    f'[vary]\n"control.kp" = {{ values = [{values}] }}\n')
    start = time.perf_counter()
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0, \
        capsys.readouterr().err
    assert main(["summarize", str(tmp_path / "out")]) == 0
    assert time.perf_counter() - start < 30


@pytest.mark.parametrize("kind", ["empty", "a folder", "in a missing folder", "a name not in UTF-8", "'..' through a missing folder"])
def test_bench_json_is_checked_before_the_figures_run(tmp_path, capsys, monkeypatch, kind):
    from visp_active import bench

    monkeypatch.setattr(bench, "run_all", lambda *a, **k: pytest.fail("the figures ran"))
    path = {"empty": "", "a folder": str(tmp_path), "in a missing folder": str(tmp_path / "no" / "b.json"),
            "a name not in UTF-8": str(tmp_path / "b\udcff.json"), "'..' through a missing folder": str(tmp_path / "x" / ".." / "b.json")}[kind]
    code = main(["bench", "--json", path])
    err = capsys.readouterr().err
    assert code == 2 and "--json" in err and "Traceback" not in err, err




def test_a_studys_memory_check_uses_the_recording_its_scenarios_run_with(tmp_path, capsys):
    """Scenarios outside study.series keep no series (record_every = 0): a long run is not refused for
    memory it never uses; the scenarios of study.series are checked at study.series_every."""
    spec = tmp_path / "s.toml"
    spec.write_text('[study]\nscenarios = 1\ncases = [4]\n[base]\n"simulation.duration" = 1e5\n')
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "a"), "--workers", "1"]) == 0, \
        capsys.readouterr().err
    spec.write_text('[study]\nscenarios = 1\ncases = [4]\nseries = [0]\nseries_every = 1\n'
                    '[base]\n"simulation.duration" = 1e5\n')
    code = main(["batch", "--spec", str(spec), "--out", str(tmp_path / "b"), "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "study.series_every" in err and "GB" in err, err
    assert not (tmp_path / "b").exists()


def test_a_link_put_in_place_of_series_during_a_run_is_refused_its_target_untouched(tmp_path):
    from visp_active.config import ConfigError
    from visp_active.studies.journal import write_series

    study, outside = tmp_path / "study", tmp_path / "outside"
    study.mkdir()
    outside.mkdir()
    (study / "series").symlink_to(outside)
    with pytest.raises(ConfigError, match="symbolic link"):
        write_series(study, 0, {"1": {"t": [0.0, 1.0]}})
    assert not any(outside.iterdir())
    (study / "series").unlink()
    (study / "series").write_text("a file")
    with pytest.raises(ConfigError, match="not a folder"):
        write_series(study, 0, {"1": {"t": [0.0, 1.0]}})




# --- properties: the one journal validator and the one path check take anything --------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(min_value=-(10**400), max_value=10**400) | st.floats()
    | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=12)


@pytest.fixture(scope="module")
def journal_study(tmp_path_factory):
    from visp_active.study import Study

    out = tmp_path_factory.mktemp("journal") / "study"
    spec = {"study": {"scenarios": 2, "cases": [1, 4]}, "base": {"simulation.duration": 0.2},
            "vary": {"control.kp": {"values": [4.0, 3.0]}, "control.kv": {"low": 3.0, "high": 5.0},
                     "poses.initial": {"grid": [[0.02, 0.0, 0.6, 0, 10, 20], [0.0, 0.02, 0.6, 10, 0, 20]]}}}
    study = Study.from_spec(spec).run(out=out, workers=1, progress=False)
    return study.spec, (out / "runs.jsonl").read_text().splitlines()


def _paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_any_edit_of_a_journal_line_is_read_or_refused_never_a_crash(journal_study, tmp_path_factory, data):
    """A line with any field replaced by any JSON value (huge integers, NaN, nested tables) is either
    a record every reader and the summary take, or refused with ConfigError naming the line."""
    from visp_active.config import ConfigError
    from visp_active.analysis.summary import summarize
    from visp_active.studies.journal import read_journal
    from visp_active.studies.table import results_frame

    spec, lines = journal_study
    record = json.loads(lines[0])
    path = data.draw(st.sampled_from(list(_paths(record))[1:]))
    value = data.draw(JSON_VALUES)
    target = record
    for key in path[:-1]:
        target = target[key]
    if data.draw(st.booleans()):
        target[path[-1]] = value
    else:
        del target[path[-1]]
    journal = tmp_path_factory.mktemp("j") / "runs.jsonl"
    journal.write_text(json.dumps(record) + "\n" + "\n".join(lines[1:]) + "\n")
    try:
        records = read_journal(journal, spec)
    except ConfigError as err:
        assert "runs.jsonl: line" in str(err)
        return
    results_frame(spec, records)
    summarize(spec, records)


@settings(max_examples=300, deadline=None)
@given(text=st.text(min_size=0, max_size=300) | st.binary(max_size=300).map(os.fsdecode))
def test_any_text_as_an_output_path_is_taken_or_refused_naming_it(tmp_path_factory, text):
    from visp_active import _io

    base = tmp_path_factory.mktemp("paths")
    try:
        out = _io.check_output_path(os.path.join(str(base), text), "paper", "--out")
    except ValueError as err:
        assert "--out" in str(err)
        return
    except Exception as err:  # noqa: BLE001 - only the environment's refusal is another kind
        from visp_active._errors import EnvironmentFailure

        assert isinstance(err, EnvironmentFailure), err
        return
    assert out.is_absolute() and len(os.fsencode(str(out))) < _io.PATH_MAX




def test_a_file_added_to_a_paper_folder_while_it_runs_is_kept_and_the_set_refused(tmp_path, capsys, monkeypatch):
    out = tmp_path / "p"
    assert main(["paper", "--out", str(out)]) == 0
    real_run = va.PaperExperiment.run

    def run_then_add(self, *args, **kwargs):
        result = real_run(self, *args, **kwargs)
        (out / "added while it ran.txt").write_text("mine")
        return result

    monkeypatch.setattr(va.PaperExperiment, "run", run_then_add)
    code = main(["paper", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "added while it ran.txt" in err and "Traceback" not in err, err
    assert (out / "added while it ran.txt").read_text() == "mine" and (out / "fig1.png").exists()
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]




def test_an_atomic_write_that_fails_names_the_file_it_was_for_not_the_temporary(tmp_path, monkeypatch):
    import tempfile

    from visp_active import _io

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(tmp_path / ".summary.json.abc123"))

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(OSError) as caught:
        _io.write_text(tmp_path / "summary.json", "{}")
    assert caught.value.filename == str(tmp_path / "summary.json") and caught.value.errno == errno.EACCES


if __name__ == "__main__":  # the tables of the kinds and what each gets
    sys.exit(subprocess.call([sys.executable, "-m", "pytest", "-q", "-rA", __file__]))


if __name__ == "__main__":  # the tables of the kinds and what each gets
    sys.exit(subprocess.call([sys.executable, "-m", "pytest", "-q", "-rA", __file__]))
