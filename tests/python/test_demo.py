"""The C++ simulator demo, installed with the package: headless, and under a virtual display (Xvfb)."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DEMO = Path(sys.executable).parent / "visp-active-demo"


def _run(args, env=None):
    return subprocess.run([*args], capture_output=True, text=True, timeout=300, env=env)


def test_demo_is_installed():
    assert DEMO.exists(), "pip install . must install visp-active-demo beside the interpreter"


def test_headless_demo_writes_frames(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    proc = _run([DEMO, "--case", "1", "--duration", "0.5", "--save", tmp_path, "--save-every", "5"], env)
    assert proc.returncode == 0, proc.stderr
    frames = sorted(tmp_path.glob("case1_*.png"))
    assert len(frames) == 7  # 31 frames at 60 Hz in 0.5 s, every 5th
    assert frames[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="Debian's xvfb is installed by `make test`")
def test_demo_under_xvfb_opens_the_window_and_writes_frames(tmp_path):
    proc = _run(["xvfb-run", "-a", DEMO, "--case", "all", "--duration", "0.3", "--save", tmp_path,
                 "--save-every", "6"])
    assert proc.returncode == 0, proc.stderr
    assert "no display" not in proc.stderr  # the vpDisplayX window and the vpPlot did open
    for case in "1234":
        assert len(list(tmp_path.glob(f"case{case}_*.png"))) == 4  # 19 frames, every 6th


def test_demo_drives_the_viper850(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    proc = _run([DEMO, "--case", "4", "--robot", "viper850", "--duration", "0.3"], env)
    assert proc.returncode == 0, proc.stderr
    assert "case 4 truth: completed" in proc.stdout


def test_demo_rejects_bad_arguments():
    proc = _run([DEMO, "--case", "7"])
    assert proc.returncode == 2 and "--case" in proc.stderr
    proc = _run([DEMO, "--rate", "fast"])
    assert proc.returncode == 2 and "not a finite number" in proc.stderr
    proc = _run([DEMO, "--robot", "hexapod"])
    assert proc.returncode == 2 and "--robot" in proc.stderr


@pytest.mark.parametrize("args, key", [
    (["--save", "FILE"], "--save"), (["--save-every", "1e20"], "--save-every"), (["--save-every", "0"], "--save-every"),
    (["--case", "2.7"], "--case"), (["--rate", "1e9"], "--rate"), (["--texture", "/etc/passwd"], "--texture")])
def test_demo_refuses_what_it_once_crashed_on_or_accepted(tmp_path, args, key):
    # issue 10: a filesystem_error, SIGFPE, a substr out of range, and silent acceptance
    afile = tmp_path / "afile"
    afile.write_text("x")
    proc = _run([DEMO, "--no-display", *[str(afile) if a == "FILE" else a for a in args]])
    assert proc.returncode == 2 and key in proc.stderr and "terminate" not in proc.stderr, proc.stderr


def test_demo_help_describes_every_option():
    proc = _run([DEMO, "--help"])
    assert proc.returncode == 0
    for option in ["--case", "--robot", "--rate", "--duration", "--initial-pose", "--save", "--save-every",
                   "--texture", "--no-display"]:
        assert option in proc.stdout + proc.stderr, option
