"""Bad input (issue 10): every kind gets exit status 2 and one line naming the file, the key and the
reason, nothing written, no traceback; from Python a ValueError with the same message.

`python tests/python/test_bad_input.py` prints the table of the kinds and what each gets.
"""
import os
import sys
from pathlib import Path

import pytest

from visp_active.cli import main
from visp_active.config import KEYS

NUMBER_KEYS = [k for k, v in KEYS.items() if v[2].__name__ == "parse_number"]
COUNT_KEYS = [k for k, v in KEYS.items() if v[2].__name__ == "_count"]
BAD_NUMBERS = {"nan": "nan", "inf": "inf", "text": '"fast"', "bool": "true"}

# (kind, TOML text or None, extra CLI arguments, text the message must hold)
IMAGE = ["--mode", "image"]  # image-mode keys are checked by the runs that use them
CASES = []
for key in NUMBER_KEYS:
    section, name = key.split(".")
    for label, value in BAD_NUMBERS.items():
        CASES.append((f"{key} = {label}", f"[{section}]\n{name} = {value}\n", [], key))
for key in COUNT_KEYS:
    section, name = key.split(".")
    for label, value in {"negative": "-1", "fraction": "2.5", "2**40": str(2**40), "2**63-1": str(2**63 - 1)}.items():
        CASES.append((f"{key} = {label}", f"[{section}]\n{name} = {value}\n", [], key))
CASES += [
    # out of range
    ("control.kp = -4", "[control]\nkp = -4.0\n", [], "control.kp"),
    ("control.kp = 1e20 (beyond Euler at dt)", "[control]\nkp = 1e20\n", [], "control.kp"),
    ("control.kv = 0", "[control]\nkv = 0.0\n", [], "control.kv"),
    ("observer.alpha = 1e300", "[observer]\nalpha = 1e300\n", [], "observer.alpha"),
    ("observer.chi_hat0 = 1e300", "[observer]\nchi_hat0 = 1e300\n", [], "observer.chi_hat0"),
    ("observer.d = -1", "[observer]\nd = -1.0\n", [], "observer.d"),
    ("active.threshold_off above threshold_on", "[active]\nthreshold_off = 0.5\nthreshold_on = 0.1\n", [],
     "active.threshold_on"),
    ("active.threshold_on = 1.5", "[active]\nthreshold_on = 1.5\n", [], "active.threshold_on"),
    ("active.seed = -0.1", "[active]\nseed = -0.1\n", [], "active.seed"),
    ("active.activation unknown", '[active]\nactivation = "sometimes"\n', [], "active.activation"),
    ("switching.nu_floor above nu_switch", "[switching]\nnu_floor = 0.1\n", [], "switching.nu_floor"),
    ("switching.align_ratio = 2", "[switching]\nalign_ratio = 2.0\n", [], "switching.align_ratio"),
    ("switching.swirl_limit = -1", "[switching]\nswirl_limit = -1.0\n", [], "switching.swirl_limit"),
    ("switching.align_when_inactive = 1", "[switching]\nalign_when_inactive = 1\n", [], "switching.align_when_inactive"),
    ("simulation.dt = 0", "[simulation]\ndt = 0.0\n", [], "simulation.dt"),
    ("simulation.dt = 1e-9", "[simulation]\ndt = 1e-9\n", [], "simulation.dt"),
    ("simulation.duration = 1e6 (memory)", "[simulation]\nduration = 1e6\n", [], "simulation.record_every"),
    ("simulation.duration wraps 32 bits", "[simulation]\ndt = 1e-6\nduration = 4294.967306\n", [],
     "simulation.duration"),
    ("simulation.duration below dt", "[simulation]\nduration = 0.0001\n", [], "simulation.duration"),
    ("simulation.converged_tolerance = 2", "[simulation]\nconverged_tolerance = 2.0\n", [],
     "simulation.converged_tolerance"),
    ("tracking.lost_timeout = 0", "[tracking]\nlost_timeout = 0.0\n", [], "tracking.lost_timeout"),
    ("limits.max_speed = 0", "[limits]\nmax_speed = 0.0\n", [], "limits.max_speed"),
    ("camera.rate above the control rate", "[camera]\nrate = 2000.0\n", IMAGE, "camera.rate"),
    ("camera.rate = 0", "[camera]\nrate = 0.0\n", IMAGE, "camera.rate"),
    ("camera.px = -800", "[camera]\npx = -800.0\n", IMAGE, "camera.px"),
    ("camera.width = 8", "[camera]\nwidth = 8\n", IMAGE, "camera.width"),
    ("camera.width = 32768", "[camera]\nwidth = 32768\n", IMAGE, "camera.width"),
    ("faults.blur_sigma = 85 (kernel wider than the image)", "[faults]\nblur_sigma = 85.0\n", IMAGE, "faults.blur_sigma"),
    ("detector.search_window not a boolean", '[detector]\nsearch_window = "yes"\n', IMAGE, "detector.search_window"),
    ("faults.drop_rate = 1.5", "[faults]\ndrop_rate = 1.5\n", IMAGE, "faults.drop_rate"),
    ("faults.noise_sigma = -1", "[faults]\nnoise_sigma = -1.0\n", IMAGE, "faults.noise_sigma"),
    ("detector.decimation = 0.5", "[detector]\ndecimation = 0.5\n", IMAGE, "detector.decimation"),
    ("detector.threads = 0", "[detector]\nthreads = 0\n", IMAGE, "detector.threads"),
    ("detector.threads = 4294967295 (an int in C++)", "[detector]\nthreads = 4294967295\n", IMAGE, "detector.threads"),
    ("detector.threads = 1025", "[detector]\nthreads = 1025\n", IMAGE, "detector.threads"),
    ("target.texture with a NUL", '[target]\ntexture = "tag\\u0000.png"\n', IMAGE, "target.texture"),
    ("--camera-rate -0.0 names the argument", None, ["--mode", "image", "--camera-rate", "-0.0"], "--camera-rate"),
    ("--camera-rate 5e-324", None, ["--mode", "image", "--camera-rate", "5e-324"], "--camera-rate"),
    ("robot.kind unknown", '[robot]\nkind = "hexapod"\n', [], "robot.kind"),
    ("robot.joints_deg of 2", "[robot]\njoints_deg = [1.0, 2.0]\n", [], "robot.joints_deg"),
    ("robot.max_joint_speed_deg = -1", "[robot]\nmax_joint_speed_deg = -1.0\n", [], "robot.max_joint_speed_deg"),
    ("robot.joints_deg beyond a limit", '[robot]\nkind = "viper850"\njoints_deg = [0.0, -105.0, 220.0, 0.0, 130.0, 0.0]\n',
     [], "robot.joints_deg"),
    ("robot.target not a pose", "[robot]\ntarget = [0.8, 0.0]\n", [], "robot.target"),
    # geometry
    ("two points", "[target]\npoints = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]\n", [], "target.points"),
    ("points of 2 coordinates", "[target]\npoints = [[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]]\n", [], "target.points"),
    ("coincident points", "[target]\npoints = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]\n",
     [], "coincide"),
    ("collinear points", "[target]\npoints = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0], [0.3, 0.0, 0.0]]\n",
     [], "collinear"),
    ("a point with nan", "[target]\npoints = [[0.0, 0.0, nan], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]\n", [],
     "target.points"),
    ("points not a list", '[target]\npoints = "square"\n', [], "target.points"),
    ("initial pose behind", "[poses]\ninitial = [0.0, 0.0, -0.5, 0.0, 0.0, 0.0]\n", [], "poses.initial"),
    ("desired pose behind", "[poses]\ndesired = [0.0, 0.0, -0.5, 0.0, 0.0, 0.0]\n", [], "poses.desired"),
    ("initial pose of 3", "[poses]\ninitial = [0.0, 0.0, 0.5]\n", [], "poses.initial"),
    ("initial pose with text", '[poses]\ninitial = [0.0, 0.0, "far", 0.0, 0.0, 0.0]\n', [], "poses.initial"),
    ("initial pose = desired pose", "[poses]\ninitial = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]\n", [], "poses.initial"),
    ("a point 0.1 mm away", "[poses]\ninitial = [0.0, 0.0, 0.0001, 0.0, 0.0, 0.0]\n", [], "limits.max_inverse_depth"),
    ("target.displacement of 2", "[target]\ndisplacement = [0.0, 0.1]\n", [], "target.displacement"),
    ("target.displacement_time = -1", "[target]\ndisplacement_time = -1.0\n", [], "target.displacement_time"),
    # structure
    ("unknown key", "[control]\nkq = 1.0\n", [], "control.kq"),
    ("unknown section", "[controls]\nkp = 1.0\n", [], "controls.kp"),
    ("a value where a table is", "control = 3\n", [], "control"),
    ("not TOML", "[control\nkp = 1", [], "not valid TOML"),
    # command line
    ("--initial-pose of 5", None, ["--initial-pose", "0", "0", "0.6", "0", "0"], "--initial-pose"),
    ("--initial-pose nan", None, ["--initial-pose", "0", "0", "nan", "0", "0", "0"], "--initial-pose"),
    ("--initial-pose behind", None, ["--initial-pose", "0", "0", "-1", "0", "0", "0"], "poses.initial"),
    ("--camera-rate 2000", None, ["--mode", "image", "--camera-rate", "2000"], "camera.rate"),
    ("--camera-rate -1", None, ["--mode", "image", "--camera-rate", "-1"], "camera.rate"),
    ("--camera-rate nan", None, ["--mode", "image", "--camera-rate", "nan"], "--camera-rate"),
    ("--robot unknown", None, ["--robot", "hexapod"], "--robot"),
    ("--mode unknown", None, ["--mode", "holographic"], "--mode"),
]


def _run(tmp_path, capsys, text, extra, config_name="bad.toml"):
    args = ["paper", "--out", str(tmp_path / "out")]
    if text is not None:
        path = tmp_path / config_name
        path.write_text(text)
        args += ["--config", str(path)]
    try:
        code = main(args + extra)
    except SystemExit as exit_:  # argparse refuses choices and counts itself
        code = exit_.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("kind, text, extra, key", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_refused_with_a_message_and_nothing_written(tmp_path, capsys, kind, text, extra, key):
    code, err = _run(tmp_path, capsys, text, extra)
    assert code == 2, err
    assert key in err and "Traceback" not in err, err
    if text is not None and not extra:
        assert str(tmp_path / "bad.toml") in err, err
    assert len([line for line in err.splitlines() if line.startswith("visp-active:")]) <= 1, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text, shown", [("[simulation]\ndt = 1e-9\n", "got 1e-09"),
                                         ("[active]\nthreshold_on = 1.5\n", "got 1.5\n"),
                                         ("[faults]\ndrop_rate = 1.5\n", "got 1.5\n")])
def test_a_refused_value_is_shown_as_given(tmp_path, capsys, text, shown):
    # not as std::to_string's six fixed decimals, which print 1e-9 as 0.000000
    code, err = _run(tmp_path, capsys, text, IMAGE if text.startswith("[faults]") else [])
    assert code == 2 and shown in err, err


TEXTURES = {
    "missing": None, "empty": b"", "truncated": (Path(__file__).parents[2] / "data" / "tag36h11_0.png").read_bytes()[:200],
    "not an image": b"hello\n" * 10,
}


@pytest.mark.parametrize("kind", [*TEXTURES, "folder", "no extension"])
def test_bad_texture_is_refused(tmp_path, capsys, kind):
    texture = tmp_path / ("tag" if kind == "no extension" else "tag.png")
    if kind == "folder":
        texture.mkdir()
    elif kind == "no extension":
        texture.write_text("x")
    elif TEXTURES[kind] is not None:
        texture.write_bytes(TEXTURES[kind])
    code, err = _run(tmp_path, capsys, f'[target]\ntexture = "{texture}"\n', ["--mode", "image"])
    assert code == 2 and "target.texture" in err and str(texture) in err and "Traceback" not in err, err


@pytest.mark.parametrize("kind, points", [
    ("five points", "[[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0], [0.0, 0.0, 0.0]]"),
    ("not a square", "[[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.1, 0.1, 0.0]]"),
])
def test_image_mode_needs_the_tags_corners(tmp_path, capsys, kind, points):
    code, err = _run(tmp_path, capsys, f"[target]\npoints = {points}\n", ["--mode", "image"])
    assert code == 2 and "target.points" in err and "Traceback" not in err, err


def test_tag_out_of_view_at_the_desired_pose(tmp_path, capsys):
    code, err = _run(tmp_path, capsys, "[poses]\ndesired = [0.5, 0.0, 0.5, 0.0, 0.0, 0.0]\n", ["--mode", "image"])
    assert code == 2 and "poses.desired" in err, err


@pytest.mark.parametrize("kind", ["a folder", "not UTF-8", "unreadable", "missing"])
def test_unreadable_config_files(tmp_path, capsys, kind):
    path = tmp_path / "config.toml"
    if kind == "a folder":
        path.mkdir()
    elif kind == "not UTF-8":
        path.write_bytes(b"[control]\nkp = 4.0 # \xff\xfe\n")
    elif kind == "unreadable":
        path.write_text("[control]\nkp = 4.0\n")
        path.chmod(0)
        if os.access(path, os.R_OK):
            pytest.skip("running as root: every file is readable")
    code = main(["paper", "--out", str(tmp_path / "out"), "--config", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and str(path) in err and "Traceback" not in err, err


@pytest.mark.parametrize("kind", ["a file", "below a file", "under /proc", "read-only", "empty", "a folder of other files"])
def test_bad_out_is_refused_before_running(tmp_path, capsys, kind):
    if kind == "a file":
        out = tmp_path / "file"
        out.write_text("x")
    elif kind == "below a file":
        (tmp_path / "file").write_text("x")
        out = tmp_path / "file" / "out"
    elif kind == "under /proc":
        out = Path("/proc/visp-active-out")
    elif kind == "read-only":
        parent = tmp_path / "ro"
        parent.mkdir()
        parent.chmod(0o555)
        if os.access(parent, os.W_OK):
            pytest.skip("running as root: every folder is writable")
        out = parent / "out"
    elif kind == "empty":
        out = ""
    else:
        out = tmp_path / "home"
        out.mkdir()
        (out / "thesis.tex").write_text("precious")
    code = main(["paper", "--out", str(out), "--initial-pose", "0.02", "0", "0.6", "0", "10", "20"])
    err = capsys.readouterr().err
    # a folder the user may not write is the environment's refusal (3), naming it; the others the path's (2)
    assert code == (3 if kind == "read-only" else 2) and "--out" in err and "Traceback" not in err, err
    if kind == "a folder of other files":
        assert (out / "thesis.tex").read_text() == "precious"


def test_python_callers_get_value_errors_with_the_same_message(tmp_path):
    from visp_active import ConfigError, PaperExperiment, load_config

    path = tmp_path / "bad.toml"
    path.write_text("[control]\nkv = -1.0\n")
    with pytest.raises(ValueError, match=r"bad\.toml.*control\.kv"):
        load_config(path)
    assert issubclass(ConfigError, ValueError)
    exp = PaperExperiment.from_config(initial_pose=[0.02, 0, 0.6, 0, 10, 20])
    exp.scenario.duration = 0.1
    exp.run(cases=[4], progress=False)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ValueError, match="other files"):
        exp.save(tmp_path / "mine")


if __name__ == "__main__":  # the table of the kinds and what each gets
    import subprocess

    sys.exit(subprocess.call([sys.executable, "-m", "pytest", "-q", "-rA", __file__]))
