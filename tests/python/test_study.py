"""Studies (issue 9): the spec, the resumable parallel batch, the Dask cluster, the summary."""
import json
import os
import re
import pickle
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pandas as pd
import pytest

from visp_active import ConfigError, Scenario, Study, StudySpec, load_config
from visp_active.cli import main
from visp_active.analysis import figures
from visp_active.studies import runners
from visp_active.studies.journal import read_journal
from visp_active.studies.runners import run_scenario

BOX = {"low": [-0.05, -0.05, 0.55, -20, -20, -45], "high": [0.05, 0.05, 0.8, 20, 20, 45]}


def _spec(scenarios=6, duration=3.0, **study):
    return {"study": {"scenarios": scenarios, "seed": 11, **study},
            "base": {"simulation.duration": duration},
            "vary": {"poses.initial": BOX, "observer.chi_hat0": {"values": [0.8, 1.0, 1.5]}}}


def _write(tmp_path, spec, name="spec.toml"):
    lines = []
    for table, body in spec.items():
        lines.append(f"[{table}]")
        for key, value in body.items():
            lines.append(f'"{key}" = {_toml(value)}')
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _toml(value):
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return json.dumps(value)


def _records(path):
    return {r["scenario"]: r for r in map(json.loads, path.read_text().splitlines())}


def test_scenario_parameters_depend_only_on_seed_and_index():
    a, b = StudySpec.from_dict(_spec(6)), StudySpec.from_dict(_spec(50))
    for i in range(6):
        assert a.parameters(i) == b.parameters(i)
    assert a.parameters(0) != a.parameters(1)
    grid = StudySpec.from_dict({**_spec(4), "vary": {"poses.initial": BOX, "faults.noise_sigma": {"grid": [0.0, 1.0]}}})
    assert grid.total == 8
    assert [grid.parameters(i)["faults.noise_sigma"] for i in range(4)] == [0.0, 1.0, 0.0, 1.0]
    assert grid.parameters(0)["poses.initial"] == grid.parameters(1)["poses.initial"], "one draw, crossed with the grid"


@pytest.mark.parametrize("change, key, reason", [
    ({"study": {"scenarios": 3, "sead": 1}}, "study.sead", "unknown key"),
    ({"base": {"control.kq": 1.0}}, "control.kq", "not a key"),
    ({"vary": {"control.kp": {"mean": 1.0}}}, "control.kp", "expected a distribution"),
    ({"vary": {"control.kp": {"low": 3.0, "high": 2.0}}}, "control.kp", "must not exceed"),
    ({"vary": {"poses.initial": {"low": [0, 0, 0.6, 0, 0], "high": [0, 0, 0.7, 0, 0]}}}, "poses.initial", "6"),
    ({"base": {"control.kp": 2.0}, "vary": {"control.kp": {"values": [1.0, 2.0]}}}, "control.kp", "both"),
    ({"vary": {"observer.chi_hat0": {"values": []}}}, "observer.chi_hat0", "non-empty"),
    ({"study": {"cases": [1, 5]}}, "study.cases", "1, 2, 3, 4"),
    ({"base": {"control.kv": -1.0}}, "control.kv", "positive"),
])
def test_malformed_specs_are_refused_before_anything_runs(tmp_path, capsys, change, key, reason):
    spec = {"study": {"scenarios": 3}, "base": {}, "vary": {}}
    for table, body in change.items():
        spec[table] = {**spec[table], **body}
    path, out = _write(tmp_path, spec), tmp_path / "out"
    assert main(["batch", "--spec", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and key in err and reason in err, err
    assert not out.exists(), "nothing is written"


def _batch_in_background(spec, out, records):
    """A batch in a session of its own (the group id is its pid), once it has written ``records``."""
    proc = subprocess.Popen([sys.executable, "-m", "visp_active.cli", "batch", "--spec", str(spec), "--out", str(out),
                             "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    journal = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (journal.exists() and journal.read_text().count("\n") >= records):
        time.sleep(0.01)
    return proc


def _indices(journal):
    return sorted(json.loads(line)["scenario"] for line in journal.read_text().splitlines())


@pytest.mark.parametrize("signum, status", [(signal.SIGKILL, -9), (signal.SIGINT, 130), (signal.SIGTERM, 143)],
                         ids=["kill -9 of all", "SIGINT", "SIGTERM"])
def test_an_interrupted_batch_resumes_to_the_records_of_an_uninterrupted_one(tmp_path, signum, status):
    spec = _write(tmp_path, _spec(16, duration=4.0))
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    assert main(["batch", "--spec", str(spec), "--out", str(whole), "--workers", "2"]) == 0
    proc = _batch_in_background(spec, cut, 4)
    if signum == signal.SIGKILL:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch and its workers, mid-run
    else:
        os.kill(proc.pid, signum)  # as Ctrl-C or `kill PID` does: the batch stops its workers itself
    assert proc.wait() == status
    journal = cut / "runs.jsonl"
    written = journal.read_text().count("\n")
    assert 4 <= written < 16, "killed mid-batch"
    assert main(["batch", "--spec", str(spec), "--out", str(cut), "--workers", "2"]) == 0
    assert _indices(journal) == list(range(16)), "every scenario exactly once"
    assert _records(journal) == _records(whole / "runs.jsonl")


def _group_alive(pgid):
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False


def test_a_batch_killed_alone_takes_its_workers_with_it_and_frees_its_folder(tmp_path):
    spec = _write(tmp_path, _spec(16, duration=4.0))
    out = tmp_path / "out"
    proc = _batch_in_background(spec, out, 2)
    os.kill(proc.pid, signal.SIGKILL)  # the batch only, as `kill -9 PID` does; its workers are left to die
    proc.wait()
    deadline = time.monotonic() + 30  # a scenario here takes well under a second; 30 s is only a hang guard
    while time.monotonic() < deadline and _group_alive(proc.pid):
        time.sleep(0.01)
    alive = _group_alive(proc.pid)
    if alive:
        os.killpg(proc.pid, signal.SIGKILL)
    assert not alive, "no worker outlives the batch"
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "2"]) == 0, "the folder is free again"
    assert _indices(out / "runs.jsonl") == list(range(16)), "every scenario exactly once"


def test_forked_workers_and_fork_server_workers_give_the_same_records(tmp_path, monkeypatch):
    methods = []
    pool = runners.ProcessPoolExecutor

    def recording(*args, mp_context, **kwargs):  # the start method of each pool the batch makes
        methods.append(mp_context.get_start_method())
        return pool(*args, mp_context=mp_context, **kwargs)

    monkeypatch.setattr(runners, "ProcessPoolExecutor", recording)
    spec = _spec(6, duration=1.0)
    assert threading.active_count() == 1, "the test process runs no other thread, so the pool forks"
    forked = Study.from_spec(spec).run(out=tmp_path / "forked", workers=2)
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        served = Study.from_spec(spec).run(out=tmp_path / "served", workers=2)
    finally:
        stop.set()
        other.join()
    assert methods == ["fork", "forkserver"]
    assert forked.records == served.records
    assert _records(tmp_path / "forked" / "runs.jsonl") == _records(tmp_path / "served" / "runs.jsonl")


def test_a_dask_local_cluster_gives_the_records_of_the_local_pool(tmp_path):
    from distributed import Client, LocalCluster

    spec = _spec(20, duration=2.0)
    pool = Study.from_spec(spec).run(out=tmp_path / "pool", workers=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        dask = Study.from_spec(spec).run(out=tmp_path / "dask", client=client)
        assert main(["batch", "--spec", str(_write(tmp_path, spec)), "--out", str(tmp_path / "cli"),
                     "--scheduler", cluster.scheduler_address]) == 0
    assert _records(tmp_path / "dask" / "runs.jsonl") == _records(tmp_path / "pool" / "runs.jsonl")
    assert _records(tmp_path / "cli" / "runs.jsonl") == _records(tmp_path / "pool" / "runs.jsonl")
    assert pool.records == dask.records


def test_another_spec_over_a_study_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    Study.from_spec(_spec(2, duration=1.0)).run(out=out, workers=1)
    assert main(["batch", "--spec", str(_write(tmp_path, _spec(2, duration=2.0))), "--out", str(out)]) == 2
    assert "another study spec" in capsys.readouterr().err
    assert main(["batch", "--spec", str(_write(tmp_path, _spec(3, duration=1.0))), "--out", str(out)]) == 2


def test_results_table_summary_and_partial_folders(tmp_path, capsys):
    out = tmp_path / "out"
    study = Study.from_spec(_spec(6, duration=3.0, series=[1])).run(out=out, workers=1)
    df = study.results
    assert isinstance(df, pd.DataFrame) and len(df) == 24
    assert {"scenario", "case", "poses.initial[5]", "observer.chi_hat0", "t_nu_1pct", "z_final", "status"} <= set(df)
    parquet = pd.read_parquet(out / "runs.parquet")
    assert len(parquet) == 24 and list(parquet["case"].unique()) == [1, 2, 3, 4]
    doc = json.loads((out / "summary.json").read_text())
    assert doc["done"] == 6 and doc["cases"]["1"]["count"] == 6
    assert set(doc["effects"]) == {"poses.initial", "observer.chi_hat0"}
    assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    series = np.load(out / "series" / "scenario_000001.npz")
    assert series["case1_nu"].size > 0 and series["case1_t"][1] == pytest.approx(0.01), "every 10 steps"
    # a partial folder: drop records and summarize what is there
    lines = (out / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])  # and half a line, as a kill leaves
    assert main(["summarize", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["done"] == 3
    assert "3 of 6 scenarios" in capsys.readouterr().out
    assert main(["summarize", str(tmp_path)]) == 2


def test_records_are_the_metrics_of_the_same_scenario_run_alone():
    from visp_active import PaperExperiment

    spec = StudySpec.from_dict(_spec(3, duration=3.0))
    record = run_scenario(spec.canonical(), 2)
    alone = PaperExperiment(spec.config(2).scenario).run(progress=False)
    again = PaperExperiment(load_config(record["parameters"]).scenario).run(progress=False)
    for case, m in record["cases"].items():
        assert m == alone.results[int(case)].metrics(), "scenario 2 of the spec, run alone: the same record"
        # the record's parameters hold the poses in theta-u degrees: read back, equal to rounding
        assert m["z_final"] == pytest.approx(again.results[int(case)].metrics()["z_final"], rel=1e-9, abs=1e-15)


def test_scenarios_and_configs_pickle():
    sc = Scenario()
    sc.kp, sc.displacement = 2.5, np.array([0.0, 0.0, 0.1])
    sc.robot.max_joint_speed = 30.0
    copy = pickle.loads(pickle.dumps(sc))
    assert copy.kp == 2.5 and copy.robot.max_joint_speed == 30.0
    np.testing.assert_array_equal(copy.displacement, sc.displacement)
    np.testing.assert_array_equal(copy.cMo, sc.cMo)
    config = pickle.loads(pickle.dumps(load_config({"camera": {"width": 320}})))
    assert config.scenario.camera.width == 320


def test_load_config_takes_a_dict():
    assert load_config({"control": {"kp": 2.0}}).scenario.kp == 2.0
    assert load_config({"control.kp": 3.0}).scenario.kp == 3.0
    with pytest.raises(ConfigError, match=r"my study: .*control\.kp"):
        load_config({"control.kp": -1.0}, source="my study")


def test_a_geometric_batch_worker_never_maps_the_detection_or_io_libraries(tmp_path):
    # The worker of a geometric study (forked from a batch that imported only what it uses) runs
    # a scenario and reads its own memory map: ViSP's core libraries are there, the detector image
    # mode needs and our vision module are not. (visp_io is: Debian's libvisp_robot links it, and
    # the robots module needs visp_robot for the Viper 850.)
    code = (
        "import sys\n"
        "from importlib import resources\n"
        "from visp_active.studies import runners, spec as specs\n"
        "def maps_after_a_scenario(spec):\n"
        "    runners.run_scenario(spec, 0)\n"
        "    return open('/proc/self/maps').read()\n"
        "spec = specs.StudySpec.from_file(resources.files('visp_active') / 'data' / 'batch-example.toml').canonical()\n"
        "spec['study'].update({'scenarios': 1, 'series': [], 'mode': 'geometric'})\n"
        "spec = specs.StudySpec.from_dict(spec).canonical()\n"
        "with runners._pool(1, ()) as pool:\n"
        "    sys.stdout.write(pool.submit(maps_after_a_scenario, spec).result())\n"
    )
    maps = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "libvisp_core" in maps and "libvisp_active_core" in maps, "the worker ran the method"
    for library in ("libvisp_detection", "libvisp_active_vision", "libapriltag"):
        assert library not in maps, library


def test_converged_means_one_thing_in_the_console_summary_table_and_figure(tmp_path, capsys):
    # converged = nu_final <= simulation.converged_tolerance nu0, each record's own flag; the
    # paper's 1e-4 is "reached_1e-4". A tolerance of 0.05 over 3-s runs makes the two differ.
    spec = {"study": {"scenarios": 6, "seed": 5, "cases": [1, 2]},
            "base": {"simulation.duration": 3.0, "simulation.converged_tolerance": 0.05},
            "vary": {"poses.initial": BOX}}
    out = tmp_path / "out"
    assert main(["batch", "--spec", str(_write(tmp_path, spec)), "--out", str(out), "--workers", "1"]) == 0
    console = capsys.readouterr().out
    table = pd.read_parquet(out / "runs.parquet")
    doc = json.loads((out / "summary.json").read_text())
    fig = figures.plot_summary(table, StudySpec.from_dict(spec), tmp_path / "s.png")
    hatched = {round(p.get_x() + p.get_width() / 2 - 0.2): p.get_height() for p in fig.axes[2].patches
               if p.get_hatch()}
    differ = False
    for case in (1, 2):
        rows = table[table["case"] == case]
        fraction = rows["converged"].mean()
        assert doc["cases"][str(case)]["converged"] == fraction
        assert doc["cases"][str(case)]["reached_1e-4"] == rows["reached_1e-4"].mean()
        assert hatched[case] == fraction
        line = next(x for x in console.splitlines() if x.startswith("converged "))
        cells = re.split(r"\s{2,}", line.strip())  # converged, then a column per case: "93.3% [70.2, 98.8]"
        assert f"{fraction:.1%}" == cells[case].split()[0], line
        differ |= rows["converged"].mean() != rows["reached_1e-4"].mean()
    assert differ, "the test needs runs converged to the tolerance but not to 1e-4"
    assert "simulation.converged_tolerance" in doc["converged_means"]


def test_a_resumed_batch_says_what_it_found_and_what_it_ran_and_writes_the_same_table(tmp_path, capsys):
    spec = _write(tmp_path, _spec(4, duration=0.5))
    out = tmp_path / "out"
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1"]) == 0
    first = pd.read_parquet(out / "runs.parquet")
    assert "(4 run in" in capsys.readouterr().out
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1"]) == 0
    assert "4 of 4 scenarios (4 found done, 0 run in 0.0 s;" in capsys.readouterr().out
    assert main(["summarize", str(out)]) == 0
    again = pd.read_parquet(out / "runs.parquet")
    assert list(again.columns) == list(first.columns) and list(first.columns[:2]) == ["scenario", "case"]
    pd.testing.assert_frame_equal(again, first)


def _as_before(journal):
    """The journal as visp-active wrote it before issue 18: the scenario's field named "index"."""
    lines = []
    for line in journal.read_text().splitlines():
        record = json.loads(line)
        record["index"] = record.pop("scenario")
        lines.append(json.dumps(record, sort_keys=True, separators=(",", ":")))
    journal.write_text("\n".join(lines) + "\n")


def test_the_scenario_has_one_name_and_journals_of_the_previous_version_still_read(tmp_path):
    spec = {"study": {"scenarios": 4, "seed": 2, "cases": [1, 4]}, "base": {"simulation.duration": 0.5},
            "vary": {"poses.initial": BOX}}
    Study.from_spec(spec).run(out=tmp_path / "new", workers=1)
    journal = (tmp_path / "new" / "runs.jsonl").read_text()
    assert all(set(json.loads(line)) == {"scenario", "spec", "parameters", "cases"} for line in journal.splitlines())
    assert list(pd.read_parquet(tmp_path / "new" / "runs.parquet").columns[:2]) == ["scenario", "case"]
    # summarize reads an old journal as the same records
    shutil.copytree(tmp_path / "new", tmp_path / "old")
    _as_before(tmp_path / "old" / "runs.jsonl")
    assert main(["summarize", str(tmp_path / "old")]) == 0
    for name in ("summary.json", "runs.parquet"):
        assert (tmp_path / "old" / name).read_bytes() == (tmp_path / "new" / name).read_bytes(), name
    # a batch resumes an old journal cut after two scenarios: old lines and new ones, the same records
    shutil.copytree(tmp_path / "new", tmp_path / "cut")
    _as_before(tmp_path / "cut" / "runs.jsonl")
    lines = (tmp_path / "cut" / "runs.jsonl").read_text().splitlines()
    (tmp_path / "cut" / "runs.jsonl").write_text("\n".join(lines[:2]) + "\n")
    resumed = Study.from_spec(spec).run(out=tmp_path / "cut", workers=1)
    assert resumed.last_run["found"] == 2 and resumed.last_run["ran"] == 2
    s = StudySpec.from_dict(spec)
    assert read_journal(tmp_path / "cut" / "runs.jsonl", s) == read_journal(tmp_path / "new" / "runs.jsonl", s)
    assert (tmp_path / "cut" / "summary.json").read_bytes() == (tmp_path / "new" / "summary.json").read_bytes()


_UNGUARDED = """
import os, sys, threading, time
from visp_active import Study
with open(sys.argv[1], "a") as f:  # one line each time this top-level code runs
    f.write(f"{{os.getpid()}}\\n")
{thread}
study = Study.from_spec({spec!r}).run(workers=2, progress=False)
print(len(study.records), __spec__ is None)
"""


@pytest.mark.parametrize("caller", ["script", "script with a thread", "python -c"])
def test_study_run_works_from_callers_without_a_main_guard(tmp_path, caller):
    """Issue 18, point 8: workers never import the caller's script, with fork (no thread) or the
    fork server (a thread of the caller's own). Without that, the script ran in each worker too
    (its top-level code 3 times) and the pool broke."""
    spec = _spec(scenarios=3, duration=1.0, cases=[1])
    thread = ("threading.Thread(target=time.sleep, args=(60,), daemon=True).start()"
              if caller == "script with a thread" else "")
    code = _UNGUARDED.format(thread=thread, spec=spec)
    ran = tmp_path / "ran.txt"
    if caller == "python -c":
        argv = [sys.executable, "-c", code, str(ran)]
    else:
        script = tmp_path / "unguarded.py"
        script.write_text(code)
        argv = [sys.executable, str(script), str(ran)]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["3", "True"]  # every record; __main__.__spec__ (None when run as a file or -c) restored
    assert len(ran.read_text().splitlines()) == 1


def test_a_robot_study_records_the_poses_the_arm_cannot_reach_and_counts_them(tmp_path, capsys):
    """Issue 18, point 10: a Viper 850 study over poses some of which the arm cannot reach (out
    of its joint limits, or at the shoulder singularity) completes; those scenarios are records of
    status "unreachable" with their message, counted by summarize like any other outcome."""
    reachable = [-0.0414, -0.0263, 0.7503, 3.2865, -16.2349, -6.0186]
    out_of_reach = [0.0478, -0.0101, 0.7899, 18.5601, -7.2699, -44.8466]
    singular = [-0.0254, -0.0338, 0.7638, -15.6156, 4.4383, -7.051]
    spec = {"study": {"scenarios": 1, "seed": 3, "cases": [1, 4]},
            "base": {"robot.kind": "viper850", "simulation.duration": 0.5},
            "vary": {"poses.initial": {"grid": [reachable, out_of_reach, singular]}}}
    assert main(["batch", "--spec", str(_write(tmp_path, spec)), "--out", str(tmp_path / "s"), "--workers", "1",
                 "--no-progress"]) == 0
    records = _records(tmp_path / "s" / "runs.jsonl")
    status = {i: {c: m["status"] for c, m in r["cases"].items()} for i, r in records.items()}
    assert status == {0: {"1": "completed", "4": "completed"}, 1: {"1": "unreachable", "4": "unreachable"},
                      2: {"1": "unreachable", "4": "unreachable"}}
    assert "cannot reach" in records[1]["cases"]["1"]["message"] and "singularity" in records[2]["cases"]["1"]["message"]
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    for case in ("1", "4"):
        assert summary["cases"][case]["status"] == {"completed": 1, "unreachable": 2}
    assert set(pd.read_parquet(tmp_path / "s" / "runs.parquet").query("scenario > 0")["status"]) == {"unreachable"}
    table = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in table if line.startswith("unreachable")] == [["unreachable", "66.7%"]]
