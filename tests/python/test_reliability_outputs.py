"""Reliability, third round: the surfaces added since the second (recordings and replay, compare,
the settings), each category on its mechanism: folders apart and locked before any work
(_io.check_apart, the output lock), a setting said once (config.flatten_table), a recording
published whole (SequenceRecorder's own folder, complete.toml last). The kinds are parametrized:
each id is one kind."""
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from visp_active import PaperExperiment, Sequence
from visp_active.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "replay-log"
SHORT = "[simulation]\nduration = 0.3\n"
SPEC = '[study]\nscenarios = 2\nseed = 1\ncases = [1]\n[vary]\n"observer.alpha" = { low = 2.0, high = 4.0 }\n'


def _locks(root: Path) -> list[Path]:
    return sorted(root.rglob(".*.lock"))


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A copy of examples/replay-log (a complete image recording)."""
    folder = tmp_path_factory.mktemp("rec") / "log"
    shutil.copytree(EXAMPLE, folder)
    return folder


# --- one printer: a name holding a newline and ESC never forges a line of the tool's own --------
FORGED = "x\nvisp-active: forged\x1b[2J"  # a newline, a line that looks like ours, a terminal's clear-screen


@pytest.mark.parametrize("command", ["paper --out", "paper --record", "batch --out", "summarize", "compare --out",
                                     "replay --out"])
def test_a_name_with_a_newline_and_esc_is_printed_escaped(tmp_path, capsys, recording, command):
    weird = tmp_path / FORGED
    config = tmp_path / "c.toml"
    config.write_text(SHORT)
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC + '[base]\n"simulation.duration" = 0.2\n')
    if command in ("summarize", "compare --out"):
        assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "A"), "--workers", "1", "--no-progress"]) in (0, 1)
        spec.write_text(SPEC + '[base]\n"simulation.duration" = 0.2\n"control.kp" = 1.5\n')
        assert main(["batch", "--spec", str(spec), "--out", str(tmp_path / "B"), "--workers", "1", "--no-progress"]) in (0, 1)
        capsys.readouterr()
    argv = {"paper --out": ["paper", "--config", str(config), "--out", str(weird), "--no-progress"],
            "paper --record": ["paper", "--config", str(config), "--out", str(tmp_path / "o"), "--record", str(weird),
                               "--no-progress"],
            "batch --out": ["batch", "--spec", str(spec), "--out", str(weird), "--workers", "1", "--no-progress"],
            "summarize": ["summarize", str(shutil.move(tmp_path / "A", weird) if command == "summarize" else "")],
            "compare --out": ["compare", str(tmp_path / "A"), str(tmp_path / "B"), "--out", str(weird)],
            "replay --out": ["replay", str(recording), "--out", str(weird)]}[command]
    assert main(argv) in (0, 1)
    printed = capsys.readouterr()
    text = printed.out + printed.err
    assert "\x1b" not in text and "\\x1b" in text, text
    assert not any(line.startswith("visp-active: forged") for line in text.splitlines()), text


# --- settings said once: a key in two spellings, in a run's configuration and in a replay's ---
@pytest.mark.parametrize("where", ["paper --config", "replay --config"])
@pytest.mark.parametrize("key, text", [("control.kp", '"control.kp" = 2.0\n[control]\nkp = 3.0\n'),
                                       ("observer.alpha", '"observer.alpha" = 2.0\n[observer]\nalpha = 3.0\n'),
                                       ("camera.latency", '"camera.latency" = 0.01\n[camera]\nlatency = 0.02\n'),
                                       ("tracking.max_latency",
                                        '"tracking.max_latency" = 0.2\n[tracking]\nmax_latency = 0.3\n'),
                                       ("detector.quad_decimate",
                                        '"detector.quad_decimate" = 1.0\n[detector]\nquad_decimate = 2.0\n'),
                                       ("active.activation",
                                        '"active.activation" = "always"\n[active]\nactivation = "excitation"\n'),
                                       ("switching.nu_switch", '"switching.nu_switch" = 0.1\n[switching]\nnu_switch = 0.2\n')],
                         ids=["control.kp", "observer.alpha", "camera.latency", "tracking.max_latency",
                              "detector.quad_decimate", "active.activation", "switching.nu_switch"])
def test_a_key_given_dotted_and_in_its_table_is_refused_naming_both(tmp_path, capsys, recording, where, key, text):
    config = tmp_path / "c.toml"
    config.write_text(text)
    if where == "paper --config":
        code = main(["paper", "--out", str(tmp_path / "out"), "--config", str(config)])
    else:
        code = main(["replay", str(recording), "--out", str(tmp_path / "out"), "--config", str(config)])
    err = capsys.readouterr().err
    assert code == 2, err
    name = key.split(".")[1]
    assert "given twice" in err and f'"{key}"' in err and f"{name} in [" in err, err
    assert not (tmp_path / "out").exists()


# --- folders apart, and the lock taken before any work ----------------------------------------
def _overlaps(tmp: Path, rec: Path):
    """(argv, the two names the refusal must hold) for each way a command's folders overlap."""
    config = tmp / "R" / "c.toml"
    spec = tmp / "S" / "s.toml"
    return {
        "paper: --record holds --out": (["paper", "--out", tmp / "R/out", "--record", tmp / "R"], ("--out", "--record")),
        "paper: --out holds --record": (["paper", "--out", tmp / "R", "--record", tmp / "R/rec"], ("--out", "--record")),
        "paper: --out is --record": (["paper", "--out", tmp / "R", "--record", tmp / "R"], ("--out", "--record")),
        "paper: --out holds --config": (["paper", "--out", tmp / "R", "--config", config], ("--out", "--config")),
        "paper: --record holds --config": (["paper", "--out", tmp / "O", "--record", tmp / "R", "--config", config],
                                           ("--record", "--config")),
        "replay: --out inside the recording": (["replay", rec, "--out", rec / "out"], ("--out", "the recording")),
        "replay: --out is the recording": (["replay", rec, "--out", rec], ("--out", "the recording")),
        "replay: --out holds the recording": (["replay", rec, "--out", rec.parent], ("--out", "the recording")),
        "replay: --out holds --config": (["replay", rec, "--out", tmp / "R", "--config", config], ("--out", "--config")),
        "compare: --out inside A": (["compare", tmp / "A", tmp / "B", "--out", tmp / "A/cmp"], ("--out", "DIR_A")),
        "compare: --out holds B": (["compare", tmp / "A", tmp / "R/B", "--out", tmp / "R"], ("--out", "DIR_B")),
        "compare: --out is A": (["compare", tmp / "A", tmp / "B", "--out", tmp / "A"], ("--out", "DIR_A")),
        "batch: --out holds --spec": (["batch", "--spec", spec, "--out", tmp / "S"], ("--out", "--spec")),
        "batch: --out is --spec's folder through ..": (["batch", "--spec", spec, "--out", tmp / "S/x/.."],
                                                     ("--out", "--spec")),
        "compare: --out holds A": (["compare", tmp / "R/B", tmp / "B", "--out", tmp / "R"], ("--out", "DIR_A")),
        "compare: --out inside B": (["compare", tmp / "A", tmp / "B", "--out", tmp / "B/cmp"], ("--out", "DIR_B")),
        "compare: --out is B": (["compare", tmp / "A", tmp / "B", "--out", tmp / "B"], ("--out", "DIR_B")),
        "compare: --out holds both": (["compare", tmp / "R/B", tmp / "R/B2", "--out", tmp / "R"], ("--out", "DIR_A")),
        # a link names the input under another name: the folders are compared where they are
        "paper: --record a link to --out": (["paper", "--out", tmp / "R", "--record", tmp / "L/R"], ("--out", "--record")),
        "replay: --out a link to the recording": (["replay", rec, "--out", tmp / "L/rec"], ("--out", "the recording")),
        "compare: --out a link to A": (["compare", tmp / "A", tmp / "B", "--out", tmp / "L/A"], ("--out", "DIR_A")),
        "batch: --out a link to --spec's folder": (["batch", "--spec", spec, "--out", tmp / "L/S"], ("--out", "--spec")),
        "paper: --record a link holding --config": (["paper", "--out", tmp / "O", "--record", tmp / "L/R",
                                                     "--config", config], ("--record", "--config")),
        "paper: --config through a link inside --out": (["paper", "--out", tmp / "R", "--config", tmp / "L/R/c.toml"],
                                                        ("--out", "--config")),
    }


OVERLAPS = list(_overlaps(Path("/t"), Path("/r")))


@pytest.mark.parametrize("kind", OVERLAPS)
def test_folders_that_overlap_are_refused_before_any_lock_or_work(tmp_path, capsys, recording, kind):
    work = tmp_path / "work"
    for folder in ("R", "S", "A", "B", "R/B", "R/B2", "L"):
        (work / folder).mkdir(parents=True, exist_ok=True)
    for name, target in (("rec", recording), ("A", work / "A"), ("S", work / "S"), ("R", work / "R")):
        (work / "L" / name).symlink_to(target)
    (work / "R" / "c.toml").write_text(SHORT)
    (work / "S" / "s.toml").write_text(SPEC)
    before = sorted(p for p in tmp_path.rglob("*")) + sorted(recording.rglob("*"))
    argv, names = _overlaps(work, recording)[kind]
    start = time.perf_counter()
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert all(n in err for n in names), err
    assert err.count("\n") == 1, err
    assert _locks(tmp_path) == [] and _locks(recording.parent) == [], "refused before any lock"
    assert sorted(p for p in tmp_path.rglob("*")) + sorted(recording.rglob("*")) == before, "nothing written"
    assert time.perf_counter() - start < 5, "refused before any work (a bound on work done, not a speed target)"


def test_replay_takes_its_lock_before_it_replays(tmp_path, capsys, recording, monkeypatch):
    """A second replay to the same folder while one runs is refused before it replays anything
    (its inputs are read and checked first: a refused input leaves no lock behind)."""
    from visp_active import _io

    out = tmp_path / "out"
    with _io.output_lock(out, "a first replay"):
        calls = []
        monkeypatch.setattr(Sequence, "replay", lambda *a, **k: calls.append(a))
        code = main(["replay", str(recording), "--out", str(out)])
    assert code == 2 and "another run is writing there" in capsys.readouterr().err
    assert calls == [], "nothing was replayed"


def test_summarize_refuses_a_study_a_batch_is_still_writing(tmp_path, capsys):
    from visp_active import _io

    spec = tmp_path / "s.toml"
    spec.write_text(SPEC + '[base]\n"simulation.duration" = 0.2\n')
    out = tmp_path / "study"
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1"]) in (0, 1)
    capsys.readouterr()
    with _io.output_lock(out, "a batch"):
        assert main(["summarize", str(out)]) == 2
    assert "another run is writing there" in capsys.readouterr().err
    assert main(["summarize", str(out)]) in (0, 1)


# --- a refused call changes nothing; settings load accepts, run ---------------------------------
def test_an_external_depth_update_refused_for_want_of_the_truth_changes_nothing():
    from visp_active import ActiveServo, ControlLaw, DepthSource, Scenario

    sc = Scenario()
    s, _ = sc.project(sc.cMo)
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.CLASSICAL, DepthSource.EXTERNAL)
    before = (servo.time, servo.measured, servo.command.copy())
    with pytest.raises(RuntimeError, match="set_true_depths|setTrueDepths"):
        servo.update(s, 0.0, np.zeros(6))
    assert (servo.time, servo.measured) == before[:2] and np.array_equal(servo.command, before[2])
    servo.set_true_depths(chi_star)
    servo.update(s, 0.0, np.zeros(6))
    assert servo.measured and servo.time == before[0], "the first accepted update is the servo's first"


@pytest.mark.parametrize("mode", ["geometric", "image"])
def test_a_latency_the_servo_cannot_keep_with_jittered_periods_is_refused_at_load(tmp_path, capsys, mode):
    """camera.latency equal to tracking.max_latency with jittered periods: a frame reaches the servo
    up to one long period later than its latency; refused at load naming the keys (it was a frame
    refused mid-run, exit 4), and run once max_latency is raised to what the message says."""
    config = tmp_path / "c.toml"
    config.write_text("[simulation]\nduration = 0.3\nperiod_jitter = 0.2\n[camera]\nlatency = 0.1\n")
    argv = ["paper", "--mode", mode, "--config", str(config), "--no-progress"]
    assert main(argv + ["--out", str(tmp_path / "o1")]) == 2
    err = capsys.readouterr().err
    assert "camera.latency" in err and "tracking.max_latency" in err and err.count("\n") == 1, err
    assert not (tmp_path / "o1").exists()
    raise_to = float(err.rsplit("raise tracking.max_latency to ", 1)[1].split()[0])
    config.write_text(config.read_text() + f"[tracking]\nmax_latency = {raise_to}\n")
    assert main(argv + ["--out", str(tmp_path / "o2")]) in (0, 1), capsys.readouterr().err


# --- a recording's file that is not a regular file: exit 2 at once, little memory ---------------
@pytest.mark.parametrize("special", ["pipe", "device", "sparse 3 GB"])
@pytest.mark.parametrize("name", ["frames.csv", "images/000001.png"])
def test_replay_of_a_recording_with_a_special_file_exits_2_at_once(tmp_path, recording, special, name):
    """The command line over RecordingFileHandle (tests/cpp/test_recording_files.cpp has every file):
    exit 2 in one line naming the file within 5 s (a bound on a hang), peak memory under 512 MB."""
    rec = shutil.copytree(recording, tmp_path / "rec")
    (rec / name).unlink()
    if special == "pipe":
        os.mkfifo(rec / name)
    elif special == "device":  # /dev/zero's numbers: endless bytes if it were read
        os.mknod(rec / name, 0o644 | __import__("stat").S_IFCHR, os.makedev(1, 5))
    else:
        with open(rec / name, "wb") as f:
            f.truncate(3 << 30)
    start = time.perf_counter()
    # the peak of this process's own memory: VmHWM (ru_maxrss would count the forking pytest's pages)
    script = ("import sys\nfrom visp_active.cli import main\ncode = main(sys.argv[1:])\n"
              "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')][0].split()[1]\n"
              "print(int(hwm) // 1024, file=sys.stderr)\nsys.exit(code)")
    proc = subprocess.run([sys.executable, "-c", script, "replay", str(rec), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=60)
    seconds = time.perf_counter() - start
    message, peak = proc.stderr.strip().rsplit("\n", 1)
    assert proc.returncode == 2 and "\n" not in message and name in message, proc.stderr
    assert seconds < 5 and int(peak) < 512, (seconds, peak)
    assert not (tmp_path / "out").exists()


# --- a run that records nothing publishes nothing ----------------------------------------------
def test_an_arm_pose_out_of_reach_records_nothing_and_publishes_nothing(tmp_path, capsys):
    """Every case of a Viper 850 run from a pose it cannot reach ends at once (unreachable): no
    control period, so no recording a replay could take is published, and no partial one left."""
    config = tmp_path / "c.toml"
    config.write_text('[robot]\nkind = "viper850"\n[simulation]\nduration = 0.3\n[poses]\n'
                      'initial = [0.0, 0.0, 3.5, 0, 0, 0]\n')
    code = main(["paper", "--config", str(config), "--out", str(tmp_path / "out"), "--record", str(tmp_path / "rec"),
                 "--no-progress"])
    out = capsys.readouterr().out
    assert code == 1 and "nothing recorded (no case ran a control period)" in out, out
    assert not (tmp_path / "rec").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".") and not p.name.endswith(".lock")] == []


def test_a_figure_of_an_earlier_summary_is_not_kept_beside_a_newer_one(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC + '[base]\n"simulation.duration" = 0.2\n')
    out = tmp_path / "study"
    assert main(["batch", "--spec", str(spec), "--out", str(out), "--workers", "1", "--no-progress"]) in (0, 1)
    assert main(["summarize", str(out), "--figure-format", "png,svg,pdf"]) in (0, 1)
    assert (out / "summary.svg").is_file() and (out / "summary.pdf").is_file()
    assert main(["summarize", str(out)]) in (0, 1)
    capsys.readouterr()
    assert not (out / "summary.svg").exists() and not (out / "summary.pdf").exists(), "stale figures removed"


def test_a_full_disk_while_recording_images_is_one_line_and_exit_3(tmp_path):
    """A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored: to the writers, a full disk) met while an
    image-mode run records: exit 3, one line naming the recording's file (not the hidden folder it
    is written in), no line of libpng's; nothing published."""
    import resource

    def limit():  # under a 1280 x 960 frame's PNG, over the tables' first 8 KB of buffered rows
        resource.setrlimit(resource.RLIMIT_FSIZE, (12000, 12000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    config = tmp_path / "c.toml"
    config.write_text("[simulation]\nduration = 0.1\n[camera]\nwidth = 1280\nheight = 960\npx = 1600.0\npy = 1600.0\n"
                      "u0 = 640.0\nv0 = 480.0\n")
    proc = subprocess.run([sys.executable, "-m", "visp_active.cli", "paper", "--mode", "image", "--config", str(config),
                           "--out", str(tmp_path / "out"), "--record", str(tmp_path / "rec"), "--no-progress"],
                          capture_output=True, text=True, preexec_fn=limit, timeout=300)
    assert proc.returncode == 3 and proc.stderr.count("\n") == 1, proc.stderr
    assert "libpng" not in proc.stderr and ".rec-" not in proc.stderr, proc.stderr
    assert str(tmp_path / "rec" / "case") in proc.stderr and "/images/" in proc.stderr, proc.stderr
    assert not (tmp_path / "rec").exists() and not (tmp_path / "out").exists()


# --- recordings published whole: kill -9 at random points of paper --record -------------------
def test_paper_record_killed_at_random_points_leaves_no_recording_or_a_complete_one(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text("[simulation]\nduration = 0.5\n")
    reference = PaperExperiment.from_config(config).run(cases=(1,))
    closed = reference.results[1]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    argv = [sys.executable, "-m", "visp_active.cli", "paper", "--config", str(config), "--no-progress"]
    start = time.perf_counter()
    first = subprocess.run(argv + ["--out", str(tmp_path / "o0"), "--record", str(tmp_path / "r0")], env=env,
                           capture_output=True, text=True)
    assert first.returncode in (0, 1) and (tmp_path / "r0").is_dir(), first.stdout + first.stderr  # 1: a 0.5 s run meets no claim
    full = time.perf_counter() - start
    rng = random.Random(27)  # our seed: the kill points
    outcomes = {"absent": 0, "partial": 0, "complete": 0}
    for k in range(1, 21):
        rec = tmp_path / f"r{k}"
        if k % 4 == 0:  # every fourth over a complete recording already there: replaced whole or kept
            shutil.copytree(tmp_path / "r0", rec)
        proc = subprocess.Popen(argv + ["--out", str(tmp_path / f"o{k}"), "--record", str(rec)], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.0, 1.1 * full))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if not rec.exists():
            outcomes["absent"] += 1
            continue
        for case in ("case1", "case2", "case3", "case4"):
            try:
                seq = Sequence.load(rec / case)
            except Exception as err:  # a partial recording: refused, and saying so
                assert "partial" in str(err) or "no such" in str(err), err
                outcomes["partial"] += 1
                break
            if case == "case1":
                result = seq.replay(case=1)
                assert np.abs(result.chi_hat - closed.chi_hat).max() <= 1e-12 * np.abs(closed.chi_hat).max()
        else:
            outcomes["complete"] += 1
    assert sum(outcomes.values()) == 20, outcomes
    assert outcomes["partial"] == 0, f"a published recording is whole: {outcomes}"


# --- accepted means usable: any value the journal's validator takes, summarize and compare handle --
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from visp_active.studies.journal import METRIC_FIELDS, METRIC_HUGE, METRIC_TINY, representable  # noqa: E402

SIGNED = ("nu_decay_rate", "joint_margin_min_deg")  # the fields that may be negative


@pytest.fixture(scope="module")
def two_studies(tmp_path_factory):
    """Two small studies that compare can pair (one [base] setting apart): their journals, as text."""
    root = tmp_path_factory.mktemp("studies")
    texts = {}
    for name, kp in (("A", 1.0), ("B", 1.5)):
        spec = root / f"{name}.toml"
        spec.write_text(SPEC.replace("scenarios = 2", "scenarios = 3")
                        + f'[base]\n"simulation.duration" = 0.2\n"control.kp" = {kp}\n')
        assert main(["batch", "--spec", str(spec), "--out", str(root / name), "--workers", "1", "--no-progress"]) in (0, 1)
        texts[name] = (root / name / "runs.jsonl").read_text()
    return root, texts


def _edited(text: str, pick) -> str:
    """The journal ``text`` with each real metric of each case replaced by pick(field, value)."""
    out = []
    for line in text.splitlines():
        record = __import__("json").loads(line)
        for metrics in record["cases"].values():
            for key, value in metrics.items():
                if isinstance(value, float) or (value is None and key.startswith("t_")):
                    metrics[key] = pick(key, value)
        out.append(__import__("json").dumps(record))
    return "\n".join(out) + "\n"


EDGES = [0.0, METRIC_TINY, METRIC_HUGE, 1.0]


def _summarize_and_compare(root, texts, work, pick):
    """Both studies' journals edited by ``pick``, then summarize each and compare them: exit 0 or 1,
    never 4 (an internal error), no warning of numpy's or matplotlib's on the console."""
    for name in ("A", "B"):
        shutil.copytree(root / name, work / name, ignore=shutil.ignore_patterns("summary.*", "report.html", "*.parquet"))
        (work / name / "runs.jsonl").write_text(_edited(texts[name], pick))
        code = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "visp_active.cli", "summarize",
                               str(work / name)], capture_output=True, text=True)
        assert code.returncode in (0, 1) and "Warning" not in code.stderr, code.stderr
    code = subprocess.run([sys.executable, "-m", "visp_active.cli", "compare", str(work / "A"), str(work / "B"),
                           "--out", str(work / "cmp")], capture_output=True, text=True)
    assert code.returncode in (0, 1) and "Warning" not in code.stderr, code.stderr


@pytest.mark.parametrize("end", ["largest", "smallest"])
def test_every_value_at_an_end_of_the_range_is_summarized_and_compared(two_studies, tmp_path, end):
    root, texts = two_studies
    _summarize_and_compare(root, texts, tmp_path, lambda k, v: METRIC_HUGE if end == "largest" else METRIC_TINY)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_any_values_the_journal_takes_are_summarized_and_compared(tmp_path_factory, two_studies, data):
    """Every real metric of both studies drawn from the accepted range: its ends, 0, and anything
    between on a log scale; negative where the field may be."""
    root, texts = two_studies

    def pick(key, value):
        x = data.draw(st.one_of(st.sampled_from(EDGES), st.floats(-50, 50).map(lambda e: 10.0 ** e)), label=key)
        if key in SIGNED and data.draw(st.booleans(), label=f"{key} < 0"):
            x = -x
        return representable(x)

    _summarize_and_compare(root, texts, tmp_path_factory.mktemp("drawn"), pick)


@pytest.mark.parametrize("value", [5e-324, 2.2e-308, 1e-51, 1e51, 1.7e308, -1e51],
                         ids=["smallest subnormal", "smallest normal", "under the range", "over the range",
                              "largest double", "negative over the range"])
def test_a_value_outside_the_range_is_refused_naming_the_field(two_studies, tmp_path, capsys, value):
    root, texts = two_studies
    shutil.copytree(root / "A", tmp_path / "A")
    field = "nu_final"
    (tmp_path / "A" / "runs.jsonl").write_text(_edited(texts["A"], lambda k, v: value if k == field else v))
    assert main(["summarize", str(tmp_path / "A")]) == 2
    err = capsys.readouterr().err
    assert f"field '{field}'" in err and "magnitude from 1e-50 to 1e+50" in err and err.count("\n") == 1, err


REAL_FIELDS = sorted(k for k, check in METRIC_FIELDS.items() if check(1.0) and not check(True) and check(None))


@pytest.mark.parametrize("field", REAL_FIELDS)
def test_each_real_metric_beyond_the_range_is_refused_naming_it(two_studies, tmp_path, capsys, field):
    root, texts = two_studies
    shutil.copytree(root / "A", tmp_path / "A")
    (tmp_path / "A" / "runs.jsonl").write_text(_edited_field(texts["A"], field, 1.7e308))
    assert main(["summarize", str(tmp_path / "A")]) == 2
    err = capsys.readouterr().err
    assert f"field '{field}' = 1.7e+308" in err and err.count("\n") == 1, err


def _edited_field(text: str, field: str, value) -> str:
    """The journal ``text`` with ``field`` of case 1 of its first record set to ``value``."""
    lines = text.splitlines()
    record = __import__("json").loads(lines[0])
    record["cases"]["1"][field] = value
    return "\n".join([__import__("json").dumps(record)] + lines[1:]) + "\n"


@pytest.mark.parametrize("x, held", [(5e-324, 0.0), (1e-51, 0.0), (-1e-51, 0.0), (1e-50, 1e-50), (1e51, 1e50),
                                     (-1.7e308, -1e50), (3.0, 3.0)])
def test_a_runs_metric_is_written_as_its_readers_take_it(x, held):
    assert representable(x) == held
    assert METRIC_FIELDS["nu_decay_rate"](representable(x))
    assert np.isnan(representable(float("nan"))), "not finite: left to json_safe (null)"


# --- any combination of the real loop's settings that load_config accepts runs ------------------
@settings(max_examples=40, deadline=None)
@given(latency=st.sampled_from([0.0, 0.001, 0.0333, 0.05, 0.099, 0.1, 0.2]),
       jitter=st.sampled_from([0.0, 0.1, 0.2, 0.5]),
       max_latency=st.sampled_from([0.01, 0.05, 0.1, 0.2, 0.3]),
       rate=st.sampled_from([0.0, 10.0, 30.0, 60.0, 1000.0]),
       dt=st.sampled_from([0.001, 0.002, 0.005]),
       lost=st.sampled_from([0.05, 0.2, 1.0]),
       startup=st.sampled_from([0.0, 0.01, 0.2]),
       robot=st.sampled_from(["free_camera", "viper850"]),
       mode=st.sampled_from(["geometric", "geometric", "geometric", "image"]))
def test_any_real_loop_settings_load_config_accepts_run(latency, jitter, max_latency, rate, dt, lost, startup, robot,
                                                        mode):
    """Latency, jitter, the servo's history, the camera's rate, the period and the timeouts drawn
    together, in either mode: either load_config refuses them (ConfigError naming a key) or a run of
    every case completes with a status, never an exception (the combination that made the servo refuse
    a frame mid-run, exit 4, was checked only at run time)."""
    from visp_active.config import ConfigError, load_config

    camera_rate = ("rate", rate or 30.0) if mode == "image" else ("geometric_rate", rate)  # image mode has frames
    table = {"camera": {"latency": latency, camera_rate[0]: camera_rate[1]},
             "simulation": {"dt": dt, "period_jitter": jitter, "duration": 0.25},
             "tracking": {"max_latency": max_latency, "lost_timeout": lost, "startup_timeout": startup},
             "robot": {"kind": robot}}
    try:
        config = load_config(table, mode=mode)
    except ConfigError as err:
        assert "\n" not in str(err) and any(k in str(err) for k in ("camera.", "simulation.", "tracking.")), err
        return
    exp = PaperExperiment(config.scenario, mode=mode, image=config.image if mode == "image" else None).run(progress=False)
    for result in exp.results.values():
        assert result.metrics()["status"] in ("completed", "target_lost", "diverged", "unreachable"), result.metrics()
