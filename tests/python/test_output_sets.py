"""Output sets (issue 10): a kill -9 at any instant leaves --out with one complete, consistent set,
the previous one or the new one; two runs into one --out never mix."""
import json
import os
import random
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest

KILLS = int(os.environ.get("KILLS", "12"))


def _paper(out, config, **kw):
    return subprocess.Popen([sys.executable, "-m", "visp_active.cli", "paper", "--out", str(out), "--config",
                             str(config)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, **kw)


WROTE = (0, 1)  # these short runs stop before converging: exit 1, their files written


def _config(tmp_path, duration):
    path = tmp_path / f"d{duration}.toml"
    path.write_text(f"[simulation]\nduration = {duration}\n")
    return path


def _consistent_set(out) -> float:
    """The duration the set in ``out`` was made with, checking its four files agree on it."""
    duration = tomllib.loads((out / "scenario.toml").read_text())["simulation"]["duration"]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["duration"] == duration
    last_t = np.loadtxt(out / "cases.csv", delimiter=",", skiprows=1)[-1, 1]
    assert last_t == pytest.approx(duration, abs=1e-6)
    png = (out / "fig1.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[-8:-4] == b"IEND", "a whole PNG"
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.tmp-")]
    return duration, leftovers


def test_kill_at_random_instants_leaves_one_consistent_set(tmp_path):
    out = tmp_path / "out"
    assert _paper(out, _config(tmp_path, 1.0)).wait() in WROTE
    new = _config(tmp_path, 2.0)
    start = time.monotonic()
    assert _paper(tmp_path / "timing", new).wait() in WROTE
    whole = time.monotonic() - start  # how long a run takes here
    rng = random.Random(10)
    seen = set()
    for _ in range(KILLS):
        proc = _paper(out, new)
        time.sleep(rng.uniform(0, whole))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        duration, _ = _consistent_set(out)
        seen.add(duration)
        if duration == 2.0:  # the new set is in place: start again from the old one
            assert _paper(out, _config(tmp_path, 1.0)).wait() in WROTE
    assert _paper(out, new).wait() in WROTE
    duration, leftovers = _consistent_set(out)
    assert duration == 2.0 and leftovers == [], "the next run removes what a killed one left"


def test_two_runs_into_one_out_never_mix(tmp_path):
    out = tmp_path / "out"
    a, b = _paper(out, _config(tmp_path, 1.0)), _paper(out, _config(tmp_path, 2.0))
    codes = sorted([a.wait(), b.wait()])
    errors = a.stderr.read().decode() + b.stderr.read().decode()
    # the second waits for nobody: refused while the first writes, or run after it
    assert codes[0] in WROTE and codes[1] in (*WROTE, 2), errors
    if codes[1] == 2:
        assert "another run is writing there" in errors
    _consistent_set(out)
    assert oct((out / "metrics.json").stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_an_empty_temporary_a_kill_left_before_its_marker_is_removed_a_users_folder_kept(tmp_path):
    # A run killed between mkdtemp and writing its marker leaves an empty ".out.tmp-XXXXXXXX":
    # removing it loses nothing. A folder of that name holding anything but our marker is a user's.
    out = tmp_path / "out"
    empty, users = tmp_path / ".out.tmp-abcd1234", tmp_path / ".out.tmp-wxyz5678"
    empty.mkdir()
    users.mkdir()
    (users / "notes.txt").write_text("mine")
    assert _paper(out, _config(tmp_path, 1.0)).wait() in WROTE
    assert not empty.exists() and (users / "notes.txt").read_text() == "mine"
