"""The command line: files written, exit statuses, bad input loses nothing."""
import json
import subprocess
import sys

import pytest

from visp_active.cli import main


def test_paper_command_writes_the_three_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["paper", "--mode", "geometric", "--out", str(out), "--initial-pose", "0.02", "0", "0.6", "0", "10",
                 "20"]) == 0
    for name in ("metrics.json", "cases.csv", "fig1.png", "scenario.toml"):
        assert (out / name).stat().st_size > 0
    assert "1 active" in capsys.readouterr().out
    doc = json.loads((out / "metrics.json").read_text())
    assert set(doc["cases"]) == {"1", "2", "3", "4"}


def test_bad_config_exits_2_and_keeps_existing_files(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "metrics.json").write_text("precious")
    bad = tmp_path / "bad.toml"
    bad.write_text("[control]\nkv = -1\n")
    assert main(["paper", "--out", str(out), "--config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "control.kv" in err
    assert (out / "metrics.json").read_text() == "precious"


def test_early_end_exits_1_with_files_written(tmp_path):
    cfg = tmp_path / "wild.toml"
    cfg.write_text("[control]\nkp = 400.0\nkv = 1.0\n[simulation]\nduration = 3.0\n")
    out = tmp_path / "wild"
    assert main(["paper", "--out", str(out), "--config", str(cfg)]) == 1
    doc = json.loads((out / "metrics.json").read_text())
    assert any(c["status"] != "completed" for c in doc["cases"].values())


def test_console_script_is_installed():
    proc = subprocess.run([sys.executable, "-m", "visp_active.cli", "paper", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "--initial-pose" in proc.stdout
    with pytest.raises(SystemExit):
        main(["paper"])  # --out is required


def test_bench_prints_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--repeats", "1", "--batch-scenarios", "4", "--json", str(out)]) == 0
    assert "frames/s" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    for key in ("step_ratio_vs_visp", "step_speedup_vs_mvtb", "image_fps", "paper_wall_s", "scaling",
                "batch_runs_per_s", "batch_efficiency", "paper_cli_wall_s", "import_s", "import_numpy_s",
                "dask_efficiency", "batch_runs_per_s_image"):
        assert key in doc
    assert doc["image_fps"] > 0 and doc["step_ratio_vs_visp"] > 0 and doc["batch_runs_per_s"] > 0
    assert doc["dask_efficiency"] > 0 and doc["batch_runs_per_s_image"] > 0
    assert doc["paper_cli_wall_s"] > doc["paper_wall_s"] > 0, "the command includes the simulation"
    assert doc["import_s"] > 0 and doc["import_numpy_s"] > 0
    assert set(doc["scaling"]) == {"4", "16", "64", "256"}
    assert main(["bench", "--repeats", "0"]) == 2


def test_bench_checks_the_mvtb_interpreter_before_measuring(tmp_path, capsys):
    assert main(["bench", "--mvtb-python", str(tmp_path / "nope")]) == 2
    assert "no such interpreter" in capsys.readouterr().err
    try:
        import machinevisiontoolbox  # noqa: F401  (the project's venv never has it: make bench-venv)
    except ImportError:
        assert main(["bench", "--mvtb-python", sys.executable]) == 2
        assert "not importable" in capsys.readouterr().err


def test_mvtb_probe_protocol(tmp_path, monkeypatch):
    # A stand-in toolbox on PYTHONPATH: the probe gets the scenario on stdin, steps IBVS, and its
    # times come back as a summary; the real toolbox runs the same code (make bench-venv).
    fake = tmp_path / "machinevisiontoolbox"
    fake.mkdir()
    (fake / "__init__.py").write_text(
        "import numpy as np\n__version__ = 'stand-in'\nSTEPS = []\n"
        "class CentralCamera:\n    rho = np.array([1e-5, 1e-5]); f = np.array([8e-3, 8e-3]); pp = np.array([320., 240.])\n"
        "    @classmethod\n    def Default(cls): return cls()\n"
        "class IBVS:\n    def __init__(self, camera, P, p_d, pose_0, graphics, lmbda):\n"
        "        assert P.shape == (3, 4) and p_d.shape == (2, 4) and not graphics\n"
        "    def init(self): pass\n    def step(self, t): STEPS.append(t)\n")
    (tmp_path / "spatialmath.py").write_text("class SE3:\n    def __init__(self, M, check=True): self.M = M\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    from visp_active import bench

    out = bench.mvtb_step_seconds(sys.executable, repeats=2, steps=3)
    assert out["repeats"] == 2 and out["toolbox_version"] == "stand-in" and 0 < out["min"] <= out["max"]
