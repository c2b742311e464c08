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
                "batch_runs_per_s", "batch_efficiency"):
        assert key in doc
    assert doc["image_fps"] > 0 and doc["step_ratio_vs_visp"] > 0 and doc["batch_runs_per_s"] > 0
    assert set(doc["scaling"]) == {"4", "16", "64", "256"}
    assert main(["bench", "--repeats", "0"]) == 2
