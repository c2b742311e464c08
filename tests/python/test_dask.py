"""Studies on a real Dask cluster (issue 18): a ``dask scheduler`` and two ``dask worker``
processes, a batch through ``--scheduler``, workers killed under it."""
import json
import subprocess
import sys
import time
from pathlib import Path

from test_study import _records, _spec, _write

from visp_active import StudySpec
from visp_active.bench import LocalDaskProcesses
from visp_active.cli import main

BATCH_S = 300  # a hang guard only: each batch here takes seconds


def _batch(spec, out, address, kill=None, after=0):
    """`visp-active batch --scheduler` in a subprocess; ``kill()`` called once its journal has
    ``after`` lines. Returns (exit status, stdout)."""
    proc = subprocess.Popen([sys.executable, "-m", "visp_active.cli", "batch", "--spec", str(spec), "--out", str(out),
                             "--scheduler", address, "--no-progress"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        if kill is not None:
            journal = out / "runs.jsonl"
            deadline = time.monotonic() + BATCH_S
            while not (journal.exists() and journal.read_text().count("\n") >= after):
                assert proc.poll() is None and time.monotonic() < deadline, "the batch ended before the kill"
                time.sleep(0.01)
            kill()
        stdout, _ = proc.communicate(timeout=BATCH_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, stdout


def test_a_batch_on_a_real_cluster_loses_a_worker_and_still_gives_the_local_pools_records(tmp_path):
    spec = _write(tmp_path, _spec(120, duration=4.0))
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "pool"), "--workers", "2"]) == 0
    with LocalDaskProcesses(2) as cluster:
        status, stdout = _batch(spec, tmp_path / "dask", cluster.address, kill=lambda: cluster.kill(0), after=8)
        assert cluster.scheduler.poll() is None and cluster.workers[1].poll() is None, "the others lived"
    assert cluster.alive() == [], "no Dask process is left behind"
    assert status == 0, stdout
    assert "Dask: 1 worker lost" in stdout, stdout
    dask, pool = _records(tmp_path / "dask" / "runs.jsonl"), _records(tmp_path / "pool" / "runs.jsonl")
    assert len(dask) == 120 and dask == pool
    assert (tmp_path / "dask" / "runs.jsonl").read_text().count("\n") == 120, "each scenario recorded once"


def test_a_scenario_that_kills_its_worker_twice_is_recorded_failed_and_the_others_run(tmp_path):
    # the preload kills the worker process whenever it starts scenario 25; the nanny starts a new
    # one. allowed-failures = 1: the scheduler gives up on a task after two workers died under it.
    killer, total = 25, 40
    spec = _write(tmp_path, _spec(total, duration=2.0))
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "pool"), "--workers", "2"]) == 0
    preload = Path(__file__).with_name("dask_kill_scenario.py")
    env = {"VISP_ACTIVE_TEST_KILL_SCENARIO": str(killer), "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1"}
    with LocalDaskProcesses(2, env=env, worker_args=("--preload", str(preload))) as cluster:
        status, stdout = _batch(spec, tmp_path / "dask", cluster.address)
    assert cluster.alive() == [], "no Dask process is left behind"
    assert status == 0, stdout
    dask, pool = _records(tmp_path / "dask" / "runs.jsonl"), _records(tmp_path / "pool" / "runs.jsonl")
    assert set(dask) == set(range(total))
    assert {i: r for i, r in dask.items() if i != killer} == {i: r for i, r in pool.items() if i != killer}
    failed = dask[killer]
    assert failed["parameters"] == StudySpec.from_file(spec).parameters(killer), "the study's settings of it"
    for case in failed["cases"].values():
        assert case["status"] == "worker_died"
        assert f"scenario {killer}, run alone, killed its Dask worker 2 times" in case["message"], case["message"]
    assert "1 scenario recorded worker_died" in stdout, stdout
    lost = int(stdout.split("Dask: ")[1].split(" worker")[0])
    assert lost >= 2, stdout  # twice alone, and twice more if it first ran in a chunk
    summary = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert summary["failed"] == 1 and summary["cases"]["1"]["status"]["worker_died"] == 1
