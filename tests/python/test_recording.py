"""Recorded sequences (issue 19): recorded from our runs, read back, replayed through the observer
and the controller; the round trips to the closed loop, the example log, and the refusals.

Relative differences are |replay - closed loop| over the run against the largest |closed loop| of
each column: a command passes through 0, so a difference is measured against what it could be of."""
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from visp_active import PaperExperiment, Sequence
from visp_active.cli import main
from visp_active.config import ConfigError, load_config

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "replay-log"
EXAMPLES = os.environ.get("VISP_ACTIVE_EXAMPLES")


def relative(a, b):
    """The largest |a - b| of each column over the run, relative to the column's largest |b|."""
    a, b = np.atleast_2d(np.asarray(a).T).T, np.atleast_2d(np.asarray(b).T).T
    scale = np.abs(b).max(axis=0)
    return float((np.abs(a - b).max(axis=0) / np.where(scale > 0, scale, 1)).max())


def _run(tmp, config: dict, mode: str, cases=(1,)):
    exp = PaperExperiment.from_config(_toml(tmp / "scenario.toml", config), mode=mode)
    exp.run(cases=cases, record=tmp / "rec")
    return exp


def _toml(path: Path, config: dict) -> Path:
    lines = []
    for section, keys in config.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {v!r}" for k, v in keys.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


# 2 s with periods of 0.7 to 1.3 ms and every frame 33 ms late: the two paths of the controller
GEOMETRIC = {"simulation": {"duration": 2.0, "period_jitter": 0.3}, "camera": {"latency": 0.033}}
# the example's camera (examples/replay-log/scenario.toml), 1.5 s
IMAGE = {"simulation": {"duration": 1.5},
         "camera": {"width": 320, "height": 240, "px": 400.0, "py": 400.0, "u0": 160.0, "v0": 120.0, "rate": 30.0,
                    "latency": 0.033},
         "faults": {"noise_sigma": 1.5, "blur_sigma": 0.8}}


@pytest.fixture(scope="module")
def geometric(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("geometric")
    return _run(tmp, GEOMETRIC, "geometric", cases=(1, 2, 3, 4)), tmp / "rec"


@pytest.fixture(scope="module")
def image(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("image")
    return _run(tmp, IMAGE, "image"), tmp / "rec"


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_a_geometric_recording_replays_to_the_closed_loops_estimates_and_commands(geometric, case):
    exp, rec = geometric
    closed = exp.results[case]
    result = Sequence.load(rec / f"case{case}").replay(case=case)
    assert len(result.t) == len(closed.t)
    np.testing.assert_array_equal(result.t, closed.t)  # the stamps, written and read back as the same doubles
    np.testing.assert_array_equal(result.frame, closed.frame)  # each late frame delivered where it was
    np.testing.assert_array_equal(result.phase, closed.phase)
    # 1e-12: the bound; the corners go through pixels, (u - u0) / px rounding once (measured: 1e-15)
    assert relative(result.chi_hat, closed.chi_hat) < 1e-12
    assert relative(result.command[:-1], closed.u[1:]) < 1e-12  # the command of period k, executed at k + 1
    np.testing.assert_allclose(result.chi, closed.chi, rtol=1e-14)  # the truth, from poses.csv (theta-u)


def test_an_image_recording_at_30_hz_replays_its_images_to_the_same_estimates(image):
    exp, rec = image
    closed = exp.results[1]
    result = Sequence.load(rec / "case1").replay()
    # 1e-9: the bound; the detector is deterministic and PNG lossless: the same corners
    assert relative(result.chi_hat, closed.chi_hat) < 1e-9
    assert relative(result.command[:-1], closed.u[1:]) < 1e-9
    np.testing.assert_array_equal(result.frame, closed.frame)


def _reencode(rec: Path, out: Path, encode) -> Path:
    """The recording with every image re-encoded to PGM through ``encode`` (PIL image -> PIL image)."""
    from PIL import Image

    shutil.copytree(rec, out)
    rows = (out / "frames.csv").read_text().splitlines()
    for k, row in enumerate(rows[1:], start=1):
        name = row.rsplit(",", 1)[1]
        encode(Image.open(out / name)).save(out / name.replace(".png", ".pgm"))
        (out / name).unlink()
        rows[k] = row.replace(".png", ".pgm")
    (out / "frames.csv").write_text("\n".join(rows) + "\n")
    return out


def _jpeg(quality):
    def encode(im):
        from io import BytesIO

        from PIL import Image

        buffer = BytesIO()
        im.save(buffer, "JPEG", quality=quality)
        return Image.open(BytesIO(buffer.getvalue()))

    return encode


def test_images_re_encoded_on_the_way_keep_the_estimate(image, tmp_path):
    exp, rec = image
    closed = exp.results[1]
    # PNG to PGM: both lossless, so not a pixel changes and neither does anything downstream
    pgm = Sequence.load(_reencode(rec / "case1", tmp_path / "pgm", lambda im: im)).replay()
    np.testing.assert_array_equal(pgm.chi_hat, Sequence.load(rec / "case1").replay().chi_hat)
    # through JPEG at quality 90 (a camera that streams JPEG), then PGM: the pixels change by 1.1 grey
    # levels on average, up to 12 (docs/recordings.md); the bound is 1 % on the estimate
    lossy = Sequence.load(_reencode(rec / "case1", tmp_path / "jpeg", _jpeg(90))).replay()
    final = np.abs(lossy.chi_hat[-1] - closed.chi_hat[-1]) / closed.chi_hat[-1]
    print(f"JPEG 90 re-encoding: final chi_hat differs by {final.max():.2e} relative (at most)")
    assert final.max() < 0.01
    assert lossy.frames["delivered"] == pgm.frames["delivered"], "the tag still found in every frame"


def test_the_example_log_replays_with_the_closed_loops_depth_errors(tmp_path, capsys):
    """examples/replay-log (make_log.py): the depth error per point at the end within 10 % of the
    closed loop's (closed_loop.json): the recording is replayed here with this machine's PNG decoder
    and AprilTag detector, which may not be those it was made with."""
    out = tmp_path / "out"
    assert main(["replay", str(EXAMPLE), "--out", str(out)]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    closed = json.loads((EXAMPLE / "closed_loop.json").read_text())
    replayed, expected = np.array(doc["depth_error_final"]), np.array(closed["depth_error_final"])
    assert np.all(np.abs(replayed - expected) <= 0.1 * np.abs(expected)), (replayed, expected)
    assert doc["frames"]["recorded"] == closed["frames"] - 1, "one frame dropped, not in the recording"
    for name in ("replay.csv", "metrics.json", "replay.png"):
        assert (out / name).stat().st_size > 0
    assert "Z_hat - Z" in capsys.readouterr().out


def test_the_example_is_small_and_its_readme_gives_the_command_that_makes_it():
    size = sum(f.stat().st_size for f in EXAMPLE.rglob("*") if f.is_file())
    assert size < 5e6, f"{size / 1e6:.1f} MB"
    readme = (EXAMPLE / "README.md").read_text()
    assert "make_log.py" in readme and "visp-active replay examples/replay-log" in readme


def test_replay_writes_its_files_and_the_figure(geometric, tmp_path, capsys):
    _, rec = geometric
    out = tmp_path / "out"
    assert main(["replay", str(rec / "case1"), "--out", str(out)]) == 0
    header = (out / "replay.csv").read_text().splitlines()[0].split(",")
    assert header[:8] == ["t", "period", "frame", "phase", "active", "indicator", "sigma2", "nu"]
    assert {"chi_hat_3", "chi_3", "cmd_wz", "wz"} <= set(header)
    doc = json.loads((out / "metrics.json").read_text())
    assert len(doc["depth_error_final"]) == 4 and doc["status"] == "ok" and doc["case"] == 1
    assert json.loads((out / ".visp-active").read_text())["kind"] == "replay"
    assert main(["replay", str(rec / "case1"), "--out", str(out), "--case", "2"]) == 0, "a replay set is replaced"
    assert json.loads((out / "metrics.json").read_text())["case"] == 2


def test_the_recording_folder_is_an_output_set_of_its_own(geometric, tmp_path):
    exp, rec = geometric
    assert json.loads((rec / ".visp-active").read_text())["kind"] == "recording"
    assert sorted(p.name for p in rec.iterdir() if p.is_dir()) == ["case1", "case2", "case3", "case4"]
    assert main(["paper", "--out", str(tmp_path / "run"), "--record", str(tmp_path / "run")]) == 2, "one folder, two sets"


def test_units_other_than_si_give_the_same_replay(geometric, tmp_path):
    """The same recording in mm, degrees and ms: the replay multiplies back to SI (rounding once per
    value, so 1e-9 of the estimate, not bit for bit)."""
    _, rec = geometric
    out = shutil.copytree(rec / "case1", tmp_path / "mm")
    toml = (out / "sequence.toml").read_text()
    toml = toml.replace('length = "m"', 'length = "mm"').replace('angle = "rad"', 'angle = "deg"').replace(
        'time = "s"', 'time = "ms"')
    toml = toml.replace("latency = 0.033", "latency = 33.0").replace("dt = 0.001", "dt = 1.0")
    toml = toml.replace("points = [[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]",
                        "points = [[-50.0, -50.0, 0.0], [50.0, -50.0, 0.0], [50.0, 50.0, 0.0], [-50.0, 50.0, 0.0]]")
    toml = toml.replace("depths = [0.5, 0.5, 0.5, 0.5]", "depths = [500.0, 500.0, 500.0, 500.0]")
    (out / "sequence.toml").write_text(toml)
    w = 180 / np.pi / 1e3  # rad/s in deg/ms; m/s is mm/ms
    scale = {"twists.csv": [1e3, 1e3, 1, 1, 1, w, w, w], "frames.csv": [1e3, 1e3] + [1] * 8,
             "poses.csv": [1e3, 1e3, 1e3, 1e3] + [180 / np.pi] * 3}
    for name, factors in scale.items():
        data = np.loadtxt(out / name, delimiter=",", skiprows=1)
        header = (out / name).read_text().splitlines()[0]
        np.savetxt(out / name, data * np.array(factors), delimiter=",", header=header, comments="", fmt="%.17g")
    si, other = Sequence.load(rec / "case1").replay(), Sequence.load(out).replay()
    assert relative(other.chi_hat, si.chi_hat) < 1e-9


def test_optional_columns_default_as_documented(geometric, tmp_path):
    """Without the arrival column a frame arrives at stamp + camera.latency, what the recorder wrote:
    the same replay; without the period column the periods are the stamps' differences (rounded
    once each); without camera.rate it is 1 / the median interval of the exposures, or 0 (a frame at
    every period) when that is under 1.5 dt."""
    _, rec = geometric
    out = shutil.copytree(rec / "case1", tmp_path / "bare")
    for name in ("frames.csv", "twists.csv"):  # their second column: arrival, period
        rows = [r.split(",") for r in (out / name).read_text().splitlines()]
        (out / name).write_text("\n".join(",".join(r[:1] + r[2:]) for r in rows) + "\n")
    bare, full = Sequence.load(out), Sequence.load(rec / "case1")
    np.testing.assert_array_equal(bare.frame_arrival, full.frame_arrival)
    np.testing.assert_allclose(bare.period[1:], full.period[1:], rtol=1e-9)
    assert relative(bare.replay().chi_hat, full.replay().chi_hat) < 1e-9
    toml = (out / "sequence.toml").read_text()
    (out / "sequence.toml").write_text("\n".join(line for line in toml.splitlines() if not line.startswith("rate")))
    assert Sequence.load(out).rate == 0, "a frame at every period: under 1.5 dt apart"


def test_a_cpp_loop_recorded_with_sequence_recorder_replays_to_its_commands(tmp_path):
    """examples/servo-camera --record: a C++ user's loop (vpSimulatorCamera) writing the format; its
    executed twist is the last command (after a saturation at 2 m/s it never reaches)."""
    if not EXAMPLES:
        pytest.skip("`make test` builds examples/servo-camera and sets VISP_ACTIVE_EXAMPLES")
    rec = tmp_path / "rec"
    proc = subprocess.run([Path(EXAMPLES) / "servo-camera" / "servo-camera", "--record", rec], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = Sequence.load(rec).replay()
    assert relative(result.command[:-1], result.twist[1:]) < 1e-12


def test_a_users_bounded_loop_replays_to_its_commands_with_no_config(tmp_path):
    """A user's loop through the public API (ActiveServo, SequenceRecorder): the servo's own speed
    bound, a 30 Hz camera 33 ms late, periods that jitter by 20 %. The recording carries the
    settings the servo ran with, so `visp-active replay` with no --config gives its commands."""
    import collections

    from visp_active import ActiveServo, ControlLaw, DepthSource, FreeCamera, SequenceRecorder, ServoSettings
    from visp_active.recording import recording_header

    sc = load_config({"control": {"max_translation_speed": 0.05, "kp": 3.0}, "observer": {"alpha": 300.0}}).scenario
    rng = np.random.default_rng(2626)
    periods = sc.dt * (1 + 0.2 * (2 * rng.random(2001) - 1))
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    servo.set_measurement_period(1 / 30)
    camera, pending, commands = FreeCamera(sc.cMo), collections.deque(), []
    recorder = SequenceRecorder(str(tmp_path / "rec"), recording_header(sc, sc.camera, 30.0))
    t = 0.0
    for k in range(2000):
        t += periods[k] if k else 0.0
        if k == 0 or np.floor(t * 30) > np.floor((t - periods[k]) * 30):
            pending.append((t, sc.project(camera.cMo)[0]))  # exposed now, arriving 33 ms later
        u = camera.velocity.copy()
        recorder.period(t, periods[k], u)
        if pending and pending[0][0] + 0.033 <= t:
            exposed, s = pending.popleft()
            recorder.frame(exposed, s, t)
            servo.update(s, exposed, u, periods[k])
        else:
            servo.update(u, periods[k])
        commands.append(servo.command.copy())
        camera.move(periods[k + 1])
        camera.set_velocity(servo.command)
    recorder.close()
    assert np.abs(np.array(commands)[:, :3]).max() <= 0.05 + 1e-12, "the bound was reached and held"
    assert main(["replay", str(tmp_path / "rec"), "--out", str(tmp_path / "out")]) == 0
    import pandas as pd

    replayed = pd.read_csv(tmp_path / "out" / "replay.csv")[[f"cmd_{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]]
    # 1e-12 m/s (rad/s): the corners go through pixels (x = (u - u0) / px rounds once), which the
    # bounded law carries to about 1e-13 of a command
    assert np.abs(replayed.to_numpy() - np.array(commands)).max() < 1e-12
    defaults = Sequence.load(tmp_path / "rec").replay(ServoSettings())
    assert np.abs(defaults.command - np.array(commands)).max() > 1e-3, "the defaults are another servo"


def test_an_arms_recording_replays_to_its_commands_with_the_limits_it_was_given(tmp_path):
    """A Viper 850 run records the limits the servo was given at each period (limits.csv):
    `visp-active replay` gives the servo's commands of the closed loop (not the executed twists,
    which the arm's own saturation may cut), and without limits.csv other commands."""
    from visp_active import Case, CaseSimulation, SequenceRecorder
    from visp_active.recording import recording_header

    sc = load_config({"robot": {"kind": "viper850"}, "simulation": {"duration": 1.0}}).scenario
    recorder = SequenceRecorder(str(tmp_path / "rec"), recording_header(sc, sc.camera, 0.0))
    sim, commands = CaseSimulation(sc, Case(1), recorder=recorder), []
    while True:
        more = sim.step()
        commands.append(sim.servo.command.copy())
        if not more:
            break
    assert sim.log.status == "completed"
    assert len(Sequence.load(tmp_path / "rec").limits) == len(commands), "a row of limits per period"
    assert main(["replay", str(tmp_path / "rec"), "--out", str(tmp_path / "out")]) == 0
    import pandas as pd

    replayed = pd.read_csv(tmp_path / "out" / "replay.csv")[[f"cmd_{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]]
    # 1e-12 m/s (rad/s): the corners go through pixels (x = (u - u0) / px rounds once)
    assert np.abs(replayed.to_numpy() - np.array(commands)).max() < 1e-12
    (tmp_path / "rec" / "limits.csv").unlink()
    marker = tmp_path / "rec" / "complete.toml"  # the marker counts the limits: edited with them
    marker.write_text(re.sub(r"(?m)^limits = \d+$", "limits = 0", marker.read_text()))
    unbounded = Sequence.load(tmp_path / "rec").replay()
    assert np.abs(unbounded.command - np.array(commands)).max() > 1e-6, "the limits shape the commands"


def test_from_python_objects_and_arrays(geometric):
    _, rec = geometric
    seq = Sequence.load(rec / "case1")
    assert seq.point_count == 4 and seq.frame_count == seq.period_count and not seq.image_frames
    assert seq.twist.shape == (seq.period_count, 6) and seq.frame_corners.shape == (seq.frame_count, 8)
    result = seq.replay({"observer": {"alpha": 200.0}})  # settings as a dict of data/paper.toml's keys
    assert result.chi_hat.shape == (seq.period_count, 4) and result.command.shape == (seq.period_count, 6)
    default = seq.replay()
    assert not np.array_equal(result.chi_hat, default.chi_hat), "alpha changes the estimate"
    fig = default.plot()
    assert len(fig.axes) == 4
    with pytest.raises(ConfigError, match="camera.latency"):
        seq.replay({"camera": {"latency": 0.05}})  # the recording's, not a setting of the replay
    with pytest.raises(ConfigError, match="case"):
        seq.replay(case=5)
    scenario = load_config({"tracking": {"max_latency": 0.02}}).scenario
    with pytest.raises(ConfigError, match=r"frames.csv row 1, delivered at twists.csv row \d+: .*max_latency"):
        seq.replay(scenario)  # frames 33 ms late, a servo that keeps 20 ms


def test_a_recorder_that_cannot_write_raises_oserror_with_its_errno_and_file(tmp_path):
    """A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored: to the writer, what a full disk is) met
    when the buffered rows are flushed: the C++ recorder's std::system_error is an OSError with
    the errno and the file's name, what the command line turns into status 3; nothing is published.
    In a process of its own: the limit is the process's."""
    script = """
import errno, resource, signal, sys
from visp_active import SequenceRecorder
from visp_active.config import load_config
from visp_active.recording import recording_header
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
config = load_config(mode="image")
recorder = SequenceRecorder(sys.argv[1], recording_header(config.scenario, config.scenario.camera, 0.0))
s, _ = config.scenario.project(config.scenario.cMo)
resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
try:
    for k in range(1000):
        recorder.frame(1e-3 * k, s)
    recorder.close()
except OSError as err:
    print(errno.errorcode[err.errno], err.filename)
"""
    out = subprocess.run([sys.executable, "-c", script, str(tmp_path / "rec")], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[0] == "EFBIG" and out[1].endswith("/frames.csv"), out
    assert not (tmp_path / "rec").exists(), "a recording that could not be written is not published"


def test_a_tag_tracker_finds_what_the_image_sensor_finds():
    """TagTracker, the detection step ImageSensor and the replay share, on a camera's own frames."""
    from visp_active import ImageSensor, TagTracker

    config = load_config(mode="image")
    cam = config.scenario.camera
    sensor = ImageSensor(config.image, config.scenario.camera, config.scenario.points)
    s = sensor.measure(config.scenario.cMo)
    tracker = TagTracker(cam.px, cam.py, cam.u0, cam.v0)
    np.testing.assert_array_equal(tracker.track(sensor.image), s)
    np.testing.assert_array_equal(tracker.corners, sensor.corners)
    tracker.predict(s)
    assert tracker.window is not None
    assert tracker.track(sensor.image) is not None and tracker.window_detections == 1 and tracker.window is None
    tracker.predict(s)
    tracker.drop()  # a lost frame consumes the prediction
    assert tracker.window is None and tracker.track(np.full((480, 640), 128, np.uint8)) is None


def test_the_desired_pose_gives_the_desired_features_and_depths(geometric, tmp_path):
    """desired.pose instead of desired.features and depths: the target projected there (in the
    recording's units: mm and degrees here)."""
    _, rec = geometric
    out = shutil.copytree(rec / "case1", tmp_path / "pose")
    toml = (out / "sequence.toml").read_text().replace('length = "m"', 'length = "mm"').replace(
        'angle = "rad"', 'angle = "deg"')
    toml = toml.replace("points = [[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]",
                        "points = [[-50.0, -50.0, 0.0], [50.0, -50.0, 0.0], [50.0, 50.0, 0.0], [-50.0, 50.0, 0.0]]")
    lines = [line for line in toml.splitlines() if not line.startswith(("features", "depths"))]
    lines.insert(lines.index("[desired]") + 1, "pose = [0.0, 0.0, 500.0, 0.0, 0.0, 0.0]")
    (out / "sequence.toml").write_text("\n".join(lines) + "\n")
    full, posed = Sequence.load(rec / "case1"), Sequence.load(out)
    np.testing.assert_allclose(posed.desired_features, full.desired_features, atol=1e-15)
    np.testing.assert_allclose(posed.desired_depths, full.desired_depths, rtol=1e-15)
