"""Malformed recordings, by category (issue 19): each kind gets exit status 2, one line naming the
file (and the row or key) and what is wrong, and nothing written to --out."""
import re
import shutil
from pathlib import Path

import pytest

from visp_active import PaperExperiment
from visp_active.cli import main

SMALL = {"simulation.duration": 0.2, "camera.latency": 0.033}
IMAGES = {"simulation.duration": 0.3, "camera.latency": 0.033, "camera.width": 320, "camera.height": 240,
          "camera.px": 400.0, "camera.py": 400.0, "camera.u0": 160.0, "camera.v0": 120.0, "camera.rate": 30.0}


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """A geometric recording (corners, 201 periods) and an image one (10 PNG frames)."""
    tmp = tmp_path_factory.mktemp("recordings")
    for name, config, mode in (("corners", SMALL, "geometric"), ("images", IMAGES, "image")):
        PaperExperiment.from_config(_toml(tmp / f"{name}.toml", config), mode=mode).run(cases=(1,), record=tmp / name)
    return tmp


def _toml(path: Path, flat: dict) -> Path:
    path.write_text("\n".join(f"{k} = {v!r}" for k, v in flat.items()) + "\n")
    return path


def replace(name, old, new):
    def change(folder):
        text = (folder / name).read_text()
        assert old in text, (name, old)
        (folder / name).write_text(text.replace(old, new, 1))
    return change


def cell(name, row, column, value):
    """Row ``row`` (1: the first under the header) of a CSV file, its column named ``column``, set to ``value``."""
    def change(folder):
        rows = [r.split(",") for r in (folder / name).read_text().splitlines()]
        rows[row][rows[0].index(column)] = value(rows) if callable(value) else value
        (folder / name).write_text("\n".join(",".join(r) for r in rows) + "\n")
    return change


def rows(name, edit):
    def change(folder):
        lines = (folder / name).read_text().splitlines()
        (folder / name).write_text("\n".join(edit(lines)) + "\n")
    return change


def remove(name):
    def change(folder):
        path = folder / name
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    return change


def write(name, data: bytes):
    def change(folder):
        (folder / name).write_bytes(data)
    return change


def small_png(folder):
    from PIL import Image

    Image.new("L", (160, 120), 128).save(folder / "images" / "000004.png")


def truncated_png(folder):
    path = folder / "images" / "000001.png"
    path.write_bytes(path.read_bytes()[:200])  # its header says 320 x 240; the pixels are cut


def points_beyond_the_bound(folder):
    """target.points of 10 001 points (SfmModel::kMaxPoints is 10 000): refused before frames.csv is read."""
    text = (folder / "sequence.toml").read_text()
    start = text.index("points = [")
    end = text.index("]]", start) + 2
    many = ", ".join(f"[{0.001 * i}, 0.0, 0.0]" for i in range(10001))
    (folder / "sequence.toml").write_text(text[:start] + f"points = [{many}]" + text[end:])


def folder_for_file(folder):
    (folder / "sequence.toml").unlink()
    (folder / "sequence.toml").mkdir()


# (kind, recording, change, what the line must say, besides the file's name)
KINDS = [
    # files
    ("a missing file: sequence.toml", "corners", remove("sequence.toml"), "sequence.toml: no such file"),
    ("a missing file: frames.csv", "corners", remove("frames.csv"), "frames.csv: no such file"),
    ("a missing file: twists.csv", "corners", remove("twists.csv"), "twists.csv: no such file"),
    ("a folder for a file", "corners", folder_for_file, "sequence.toml: is a folder"),
    # sequence.toml
    ("a unit left out", "corners", replace("sequence.toml", 'time = "s"\n', ""), "key 'units.time' is missing"),
    ("an unknown unit", "corners", replace("sequence.toml", 'length = "m"', 'length = "inch"'), "key 'units.length'"),
    ("an unknown key", "corners", replace("sequence.toml", "version = 1", "version = 1\ncolour = 'red'"),
     "unknown key 'colour'"),
    ("a wrong type", "corners", replace("sequence.toml", "px = 800.0", 'px = "800"'), "key 'camera.px': expected a number"),
    ("not TOML", "corners", write("sequence.toml", b"[camera\npx = "), "not valid TOML"),
    ("another format version", "corners", replace("sequence.toml", "version = 1", "version = 2"), "key 'version'"),
    ("no desired features", "corners", rows("sequence.toml", lambda ls: [x for x in ls if not x.startswith("features")]),
     "the desired features or the desired pose"),
    ("desired features of 3 points", "corners", replace("sequence.toml", ", [240.0, 320.0]]", "]"),
     "key 'desired.features': expected 4 values"),
    ("an image of no pixel", "corners", replace("sequence.toml", "width = 640", "width = 0"), "key 'camera.width'"),
    ("more points than the live path takes", "corners", points_beyond_the_bound,
     "key 'target.points': at most 10000 points"),
    ("a camera beyond the live path's 64 Mpx", "images",
     lambda f: [replace("sequence.toml", old, new)(f) for old, new in (("width = 320", "width = 16384"),
                                                                        ("height = 240", "height = 16384"))],
     "16384 x 16384 pixels: at most 67108864 (64 Mpx)"),
    ("a negative latency", "corners", replace("sequence.toml", "latency = 0.033", "latency = -0.033"),
     "camera.latency must be >= 0"),
    # complete.toml, the marker written last (a partial or edited recording)
    ("no marker", "corners", remove("complete.toml"), "complete.toml: missing: a partial recording"),
    ("a marker counting more frames", "corners", replace("complete.toml", "frames = ", "frames = 1"),
     "the tables hold 201: a partial or edited recording"),
    ("a marker counting more periods", "corners", replace("complete.toml", "periods = ", "periods = 9"),
     "a partial or edited recording"),
    ("a table cut short", "corners", rows("twists.csv", lambda ls: ls[:-5]), "periods = 201, the tables hold 196"),
    ("a marker with an unknown key", "corners", replace("complete.toml", "limits = 0", "limits = 0\nextra = 1"),
     "unknown key 'extra'"),
    ("a marker's count not an integer", "corners", replace("complete.toml", "poses = 201", 'poses = "201"'),
     "key 'poses' is not an integer"),
    ("a marker that is not TOML", "corners", write("complete.toml", b"frames = = 3\n"), "complete.toml: not valid TOML"),
    ("a folder for the marker", "corners", lambda f: [(f / "complete.toml").unlink(), (f / "complete.toml").mkdir()],
     "complete.toml"),
    # the tables' structure
    ("an empty table", "corners", rows("frames.csv", lambda ls: ls[:1]), "frames.csv: no rows"),
    ("an empty file", "corners", write("twists.csv", b""), "twists.csv: empty"),
    ("a row of the wrong width", "corners", rows("twists.csv", lambda ls: ls[:5] + [ls[5].rsplit(",", 1)[0]] + ls[6:]),
     "twists.csv row 5: 7 cells, the header has 8"),
    ("a cell that is not a number", "corners", cell("twists.csv", 3, "vx", "abc"), "row 3: vx = 'abc' is not a number"),
    ("an unknown column", "corners", replace("twists.csv", "vx,", "vq,"), "unknown column 'vq'"),
    ("a column twice", "corners", replace("poses.csv", "ty,", "tx,"), "column 'tx' twice"),
    ("a missing corner column", "corners", rows("frames.csv", lambda ls: [x.rsplit(",", 1)[0] for x in ls]),
     "column 'v_3' is missing"),
    ("a binary file", "corners", write("frames.csv", b"\xff\xfe\x00garbage"), "frames.csv: not UTF-8 text"),
    # the values
    ("a non-monotone stamp", "corners", cell("twists.csv", 10, "stamp", "0.0005"), "twists.csv row 10: stamp 0.0005 s is before row 9's"),
    ("duplicated stamps", "corners", cell("frames.csv", 4, "stamp", lambda r: r[3][0]), "frames.csv row 4: stamp 0.002 s is the same as row 3's"),
    ("NaN in a twist", "corners", cell("twists.csv", 7, "vy", "nan"), "twists.csv row 7: vy = nan is not finite"),
    ("infinity in a corner", "corners", cell("frames.csv", 2, "u_1", "inf"), "frames.csv row 2: a coordinate = inf"),
    ("a negative period", "corners", cell("twists.csv", 3, "period", "-0.001"), "twists.csv row 3: period = -0.001 s"),
    ("a period the stamps disagree with", "corners", cell("twists.csv", 3, "period", "0.002"),
     "twists.csv row 3: period = 0.002 s, but the stamps are 0.001 s apart"),
    ("an arrival before its exposure", "corners", cell("frames.csv", 5, "arrival", "0"),
     "frames.csv row 5: arrival 0 s is before its exposure"),
    ("a frame before the first period", "corners", cell("frames.csv", 1, "stamp", "-0.5"),
     "frames.csv row 1: stamp -0.5 s is before the first control period"),
    ("NaN in a pose", "corners", cell("poses.csv", 2, "tx", "nan"), "poses.csv row 2: tx = nan is not finite"),
    # images
    ("an image that does not exist", "images", remove("images/000003.png"),
     "frames.csv row 4: image 'images/000003.png': no such file"),
    ("a text file as an image", "images", write("images/000002.png", b"not an image, but a text of some length"),
     "frames.csv row 3: image 'images/000002.png': not a PNG or PGM file"),
    ("an image of another size", "images", small_png, "frames.csv row 5: image 'images/000004.png' is 160x120 pixels"),
    ("an image outside the folder", "images", cell("frames.csv", 1, "image", "../images/000000.png"),
     "frames.csv row 1: image '../images/000000.png': not a name inside"),
    ("a truncated PNG", "images", truncated_png, "frames.csv row 2: image 'images/000001.png' cannot be read"),
    # what ViSP's reader would take otherwise than it is (vpImageIo::readPGM: binary, levels unscaled)
    ("a PGM of maxval 0", "images", write("images/000002.png", b"P5\n320 240\n0\n" + bytes(320 * 240)),
     "frames.csv row 3: image 'images/000002.png': a PGM of maxval 0"),
    ("a 16-bit PGM", "images", write("images/000002.png", b"P5\n320 240\n65535\n" + bytes(2 * 320 * 240)),
     "a PGM of maxval 65535"),
    ("a plain PGM", "images", write("images/000002.png", b"P2\n320 240\n255\n" + b"0 " * (320 * 240)),
     "frames.csv row 3: image 'images/000002.png': a plain (P2) PGM"),
]


@pytest.mark.parametrize("kind, recording, change, message", KINDS, ids=[k[0] for k in KINDS])
def test_a_malformed_recording_exits_2_naming_the_file_and_row_and_writes_nothing(
        recordings, tmp_path, capsys, kind, recording, change, message):
    folder = shutil.copytree(recordings / recording / "case1", tmp_path / "rec")
    change(folder)
    out = tmp_path / "out"
    assert main(["replay", str(folder), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err, f"one line: {err}"
    assert str(folder) in err and message in err, f"{kind}: {err}"
    # nothing written; the lock beside --out, taken before the replay runs (an image is decoded only
    # then), is not an output
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir() if p.name != ".out.lock") == ["rec"]


SETTINGS = [
    ("a key of the recording's", {"camera.latency": 0.05}, "key 'camera.latency': a replay takes"),
    ("a frame later than the servo keeps", {"tracking.max_latency": 0.02},
     "frames.csv row 1, delivered at twists.csv row 34"),
    ("the oracle without poses", {"active.activation": "oracle"}, "the truth is read from poses.csv"),
    ("a bad gain", {"observer.alpha": -1.0}, "observer.alpha"),
]


@pytest.mark.parametrize("kind, config, message", SETTINGS, ids=[k[0] for k in SETTINGS])
def test_settings_a_replay_cannot_use_exit_2(recordings, tmp_path, capsys, kind, config, message):
    folder = shutil.copytree(recordings / "corners" / "case1", tmp_path / "rec")
    (folder / "poses.csv").unlink()  # a recording without the truth, as a real camera's is
    marker = folder / "complete.toml"  # which counts the rows of each table: edited with them
    marker.write_text(re.sub(r"(?m)^poses = \d+$", "poses = 0", marker.read_text()))
    out = tmp_path / "out"
    assert main(["replay", str(folder), "--out", str(out), "--config", str(_toml(tmp_path / "c.toml", config))]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err, err
    assert not out.exists()


def test_times_in_seconds_under_a_header_saying_ms_are_said(recordings, tmp_path, capsys):
    """Stamps, dt and rate all scale with units.time, so a header saying "ms" over times in seconds
    is a valid recording of a 1 MHz loop: replayed, and said in a note (not a refusal)."""
    folder = shutil.copytree(recordings / "corners" / "case1", tmp_path / "rec")
    replace("sequence.toml", 'time = "s"', 'time = "ms"')(folder)
    assert main(["replay", str(folder), "--out", str(tmp_path / "out")]) in (0, 1)
    err = capsys.readouterr().err
    assert 'control.dt = 1e-06 s, a loop at 1e+06 Hz; times written in s under units.time = "ms" read so' in err, err


def test_a_recording_that_is_not_a_folder(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert main(["replay", str(tmp_path / "file"), "--out", str(tmp_path / "out")]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "none"), "--out", str(tmp_path / "out")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
