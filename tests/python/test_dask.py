"""Studies on a real Dask cluster (issue 18): a ``dask scheduler`` and two ``dask worker``
processes, a batch through ``--scheduler``, workers killed under it."""
import json
import os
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


# --- the Dask path fails as the rest does: one line, exit 3 (2 for what cannot be used), resumable -----
FAIL_S = 30  # the bound on each failure: a hang guard, not a speed target


def _one_line_failure(status, stdout, expected_status):
    lines = [line for line in stdout.splitlines() if line.strip()]
    assert status == expected_status, stdout
    assert "Traceback" not in stdout and len(lines) == 1, stdout


def _timed_batch(spec, out, address, *extra):
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "visp_active.cli", "batch", "--spec", str(spec), "--out", str(out),
                           "--scheduler", address, "--no-progress", *extra], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=BATCH_S)
    return proc.returncode, proc.stdout, time.monotonic() - start


def test_a_listener_that_never_answers_exits_3_within_the_handshakes_bound(tmp_path):
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    accepted = []
    threading.Thread(target=lambda: accepted.append(server.accept()), daemon=True).start()
    spec = _write(tmp_path, _spec(4, duration=0.3))
    status, stdout, seconds = _timed_batch(spec, tmp_path / "out", f"tcp://127.0.0.1:{server.getsockname()[1]}")
    server.close()
    _one_line_failure(status, stdout, 3)
    assert seconds < FAIL_S, seconds
    assert not (tmp_path / "out").exists(), "refused before the folder is touched"


def test_a_listener_announcing_a_huge_frame_exits_3_in_one_line(tmp_path):
    """A peer that answers Dask's handshake with a frame header claiming 2^64 - 1 bytes, then
    nothing: refused or timed out, never read into memory, one line, exit 3."""
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))

    def answer():
        conn, _ = server.accept()
        conn.sendall(b"\xff" * 8 + b"\xff" * 8)  # the count of frames, then a frame's length: 2^64 - 1
        time.sleep(FAIL_S)
        conn.close()

    threading.Thread(target=answer, daemon=True).start()
    spec = _write(tmp_path, _spec(4, duration=0.3))
    status, stdout, seconds = _timed_batch(spec, tmp_path / "out", f"tcp://127.0.0.1:{server.getsockname()[1]}")
    server.close()
    _one_line_failure(status, stdout, 3)
    assert seconds < FAIL_S, seconds


def test_a_server_of_another_protocol_and_a_closed_port_exit_3_in_one_line(tmp_path):
    """A web server where the scheduler should be (it answers HTTP and hangs up), and a port where
    nothing listens: one line, exit 3, within the bound, the folder untouched."""
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))

    def answer():
        conn, _ = server.accept()
        conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
        conn.close()

    threading.Thread(target=answer, daemon=True).start()
    spec = _write(tmp_path, _spec(4, duration=0.3))
    closed = socket.create_server(("127.0.0.1", 0))
    closed_port = closed.getsockname()[1]
    closed.close()  # nothing listens there now
    for address in (f"tcp://127.0.0.1:{server.getsockname()[1]}", f"tcp://127.0.0.1:{closed_port}"):
        status, stdout, seconds = _timed_batch(spec, tmp_path / "out", address)
        _one_line_failure(status, stdout, 3)
        assert seconds < FAIL_S and not (tmp_path / "out").exists(), (address, seconds)
    server.close()


def test_tls_without_certificates_exits_3_and_ucx_not_installed_exits_2(tmp_path):
    spec = _write(tmp_path, _spec(4, duration=0.3))
    with LocalDaskProcesses(0) as cluster:
        port = cluster.address.rsplit(":", 1)[1]
        status, stdout, seconds = _timed_batch(spec, tmp_path / "tls", f"tls://127.0.0.1:{port}")
        _one_line_failure(status, stdout, 3)
        assert seconds < FAIL_S and "tls://" in stdout, stdout
        status, stdout, seconds = _timed_batch(spec, tmp_path / "ucx", f"ucx://127.0.0.1:{port}")
        _one_line_failure(status, stdout, 2)
        assert "ucx" in stdout and seconds < FAIL_S, stdout


def test_a_cluster_without_a_worker_ends_after_no_worker_timeout_and_the_journal_resumes(tmp_path):
    spec = _write(tmp_path, _spec(4, duration=0.3))
    with LocalDaskProcesses(0) as cluster:
        status, stdout, seconds = _timed_batch(spec, tmp_path / "out", cluster.address, "--no-worker-timeout", "3")
    _one_line_failure(status, stdout, 3)
    assert "no worker for 3 s" in stdout and seconds < FAIL_S, stdout
    assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0


def test_a_scheduler_killed_mid_batch_exits_3_and_the_journal_resumes_locally(tmp_path):
    total = 60
    spec = _write(tmp_path, _spec(total, duration=2.0))
    out = tmp_path / "out"
    with LocalDaskProcesses(1) as cluster:
        start = time.monotonic()
        status, stdout = _batch(spec, out, cluster.address, kill=lambda: os.killpg(cluster.scheduler.pid, 9), after=4)
        seconds = time.monotonic() - start
    _one_line_failure(status, stdout, 3)
    assert "lost mid-batch" in stdout and seconds < FAIL_S + 60, stdout
    done = len(_records(out / "runs.jsonl"))
    assert 4 <= done < total
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "2"]) == 0
    assert len(_records(out / "runs.jsonl")) == total
