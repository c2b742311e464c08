"""The reader of the recording format (C++'s Sequence::load, bound as visp_active.Sequence.load)
against Python's tomllib as the oracle of TOML: any spelling of a header that TOML reads as the
same table reads as the same sequence; any text the reader takes, tomllib takes, with the values
the reader took; what it refuses is one line naming the file. And Sequence.save reads back."""
import math
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visp_active import Sequence
from visp_active.config import ConfigError

HEADER = {
    "version": 1,
    "units": {"length": "m", "angle": "rad", "time": "s", "image": "px"},
    "camera": {"px": 400.0, "py": 410.0, "u0": 160.0, "v0": 120.0, "width": 320, "height": 240, "rate": 0.0,
               "latency": 0.033},
    "target": {"points": [[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]},
    "desired": {"features": [[120.0, 80.0], [200.0, 80.0], [200.0, 160.0], [120.0, 160.0]],
                "depths": [0.5, 0.5, 0.5, 0.5]},
    "control": {"dt": 0.001},
}
SCALE = {"length": {"m": 1.0, "mm": 1e-3}, "time": {"s": 1.0, "ms": 1e-3}}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A small corner recording: three periods, two frames; its sequence.toml written per example."""
    rec = tmp_path_factory.mktemp("format") / "rec"
    rec.mkdir()
    (rec / "twists.csv").write_text("stamp,vx,vy,vz,wx,wy,wz\n0,0,0,0,0,0,0\n0.001,0.1,0,0,0,0,0\n0.002,0,0,0,0,0,0\n")
    corners = ",".join(f"u_{i},v_{i}" for i in range(4))
    (rec / "frames.csv").write_text(f"stamp,{corners}\n0,{','.join(['100'] * 8)}\n0.001,{','.join(['101'] * 8)}\n")
    (rec / "complete.toml").write_text("frames = 2\nperiods = 3\nposes = 0\nlimits = 0\n")  # a hand-written one's last file
    return rec


def _number(x, style: int) -> str:
    """A TOML spelling of the number x (an int or a float), one of several equal ones."""
    if isinstance(x, int):
        return [str(x), f"+{x}", f"0x{x:x}" if x >= 0 else str(x), "_".join(str(x))][style % 4]
    text = repr(x)
    whole, _, fraction = text.partition(".")
    grouped = "_".join(whole) + "." + fraction if whole.isdigit() and fraction.isdigit() else text  # 1_6_0.0
    exponent = f"{x:e}" if float(f"{x:e}") == x else text
    return [text, exponent, f"+{text}" if x >= 0 else text, grouped][style % 4]


def _value(v, style: int) -> str:
    if isinstance(v, str):
        return [f'"{v}"', f"'{v}'"][style % 2]
    if isinstance(v, list):
        sep = [", ", ",", " , ", ",\n  "][style % 4]
        return "[" + sep.join(_value(x, style // 4 + i) for i, x in enumerate(v)) + ("," if style % 3 == 0 else "") + "]"
    return _number(v, style)


def _key(k: str, style: int) -> str:
    return [k, f'"{k}"', f"'{k}'"][style % 3]


def spell(header: dict, styles: list[int]) -> str:
    """header as TOML, each table in one of three forms ([table], dotted keys, an inline table) and
    each key and value in one of its spellings, chosen by styles; comments and blank lines between."""
    it = iter(styles * 50)
    top, tables = [], []
    for section, body in header.items():
        if not isinstance(body, dict):
            top.append(f"{_key(section, next(it))} = {_value(body, next(it))}")
            continue
        form = next(it) % 3
        pairs = [(_key(k, next(it)), _value(v, next(it))) for k, v in body.items()]
        if form == 0:
            tables.append(f"[{_key(section, next(it))}]  # a comment\n" + "\n".join(f"{k} = {v}" for k, v in pairs))
        elif form == 1:
            top.append("\n".join(f"{_key(section, next(it))}.{k} = {v}" for k, v in pairs))
        else:
            top.append(f"{_key(section, next(it))} = {{" + ", ".join(f"{k} = {v.replace(chr(10), '')}" for k, v in pairs)
                       + "}")
    end = "\r\n" if next(it) % 2 else "\n"
    return ("\n\n".join(top + tables) + "\n").replace("\n", end)


def _load(folder: Path, text: str):
    (folder / "sequence.toml").write_bytes(text.encode("utf-8", "surrogatepass"))
    return Sequence.load(folder)


def _expected(table: dict) -> dict:
    """What a sequence read from the TOML table ``table`` (tomllib's) holds, in SI units."""
    units, camera = table["units"], table["camera"]
    length, time = SCALE["length"][units["length"]], SCALE["time"][units["time"]]
    pixels = np.array(table["desired"]["features"], dtype=float)
    return {"px": camera["px"], "py": camera["py"], "width": camera["width"], "height": camera["height"],
            "latency": camera.get("latency", 0) * time, "dt": table["control"]["dt"] * time,
            "points": np.array(table["target"]["points"], dtype=float) * length,
            "desired_features": np.column_stack([(pixels[:, 0] - camera["u0"]) / camera["px"],
                                                 (pixels[:, 1] - camera["v0"]) / camera["py"]]).ravel()}


def _check(seq, expected: dict):
    for key, value in expected.items():
        np.testing.assert_array_equal(np.asarray(getattr(seq, key)), value, err_msg=key)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.integers(0, 11), min_size=8, max_size=40))
def test_any_spelling_toml_reads_as_the_header_reads_as_its_sequence(folder, styles):
    text = spell(HEADER, styles)
    assert tomllib.loads(text) == HEADER, "the spelling is TOML for the same table (the oracle's word)"
    _check(_load(folder, text), _expected(HEADER))


CANONICAL = spell(HEADER, [0])
ALPHABET = "[]{}=,.\"'#\n\r\t 0123456789e_+-xabinf\\\x00\x7f\u00e9\ud800"


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(CANONICAL)), st.integers(0, 2), st.sampled_from(ALPHABET)),
                min_size=1, max_size=4))
def test_a_damaged_header_reads_as_tomllib_reads_it_or_is_refused_in_one_line(folder, edits):
    """A header damaged by a few edits (a character deleted, inserted or replaced): when the reader
    takes it, tomllib takes it too and the sequence holds tomllib's values; when it refuses it, the
    error is one line naming sequence.toml. It never takes what tomllib refuses."""
    text = CANONICAL
    for at, how, char in edits:
        at = min(at, len(text))
        text = text[:at] + (char if how else "") + text[at + (how != 1):]
    try:
        seq = _load(folder, text)
    except ConfigError as err:
        message = str(err)
        assert "\n" not in message and message.startswith(str(folder / "sequence.toml")), message
        return
    table = tomllib.loads(text)  # raises if the reader took what is not TOML
    _check(seq, _expected(table))


def test_a_subnormal_or_huge_value_is_refused_naming_the_key(folder):
    for value, message in (("1e-310", "subnormal"), ("1e400", "range of a double"), ("1e16", "at most 1e+15"),
                           ("inf", "finite"), ("nan", "finite"), ("true", "expected a number, got true")):
        text = CANONICAL.replace("px = 400.0", f"px = {value}")
        assert tomllib.loads(text)["camera"]["px"] is not None
        with pytest.raises(ConfigError, match=f"key 'camera.px': .*{re.escape(message)}"):
            _load(folder, text)


def test_a_saved_sequence_reads_back_as_itself(folder, tmp_path):
    (folder / "sequence.toml").write_text(CANONICAL)
    seq = Sequence.load(folder)
    seq.save(tmp_path / "saved")
    again = Sequence.load(tmp_path / "saved")
    for key in ("period_stamp", "period", "twist", "frame_stamp", "frame_arrival", "frame_corners", "points"):
        np.testing.assert_array_equal(getattr(again, key), getattr(seq, key), err_msg=key)
    # the desired features go through pixels: u = px * x + u0 written, x = (u - u0) / px read (an ulp)
    np.testing.assert_allclose(again.desired_features, seq.desired_features, rtol=0, atol=2 * math.ulp(1.0))
    seq.period_stamp = np.array([0.0, 0.001, 0.001])
    with pytest.raises(ConfigError, match="twists.csv row 3: stamp 0.001 s is the same as row 2's"):
        seq.save(tmp_path / "refused")
    assert not (tmp_path / "refused").exists(), "validated before anything is written"


def test_the_python_class_is_the_bound_one_and_loads_a_path_or_a_string(folder):
    (folder / "sequence.toml").write_text(CANONICAL)
    a, b = Sequence.load(folder), Sequence.load(str(folder))
    assert type(a) is Sequence and a.folder == b.folder == str(folder)
    shutil.rmtree(folder / "missing", ignore_errors=True)
    with pytest.raises(ConfigError, match="no such folder"):
        Sequence.load(folder / "missing")
    images = Sequence.load(Path(__file__).parents[2] / "examples" / "replay-log")
    assert images.frame_image[:2] == ["images/000000.png", "images/000001.png"]  # a list of str
    assert len(images.frame_image) == images.frame_count and a.frame_image == []
