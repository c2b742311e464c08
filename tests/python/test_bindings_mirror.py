"""The bindings are the C++ API's mirror: every public member of every public header is bound by the
naming rule of visp_active's docstring, or listed below as deliberately left out, with why.

The headers are read by a small parser of their own style (one declaration per statement, inline
bodies, doxygen comments); a member it finds and the bindings lack fails the test, and so does an
entry of LEFT_OUT that the bindings now have or that the headers no longer declare.
"""
import importlib
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODULES = ("core", "recording", "robots", "vision", "simulation")

KEYWORDS = {"const", "static", "virtual", "explicit", "inline", "constexpr", "override", "noexcept", "final"}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r"^\s*#[^\n]*", " ", text, flags=re.M)


def statements(body):
    """Top-level statements of a brace block's inside: (text without inline bodies, nested block or None)."""
    out, cur, i, n = [], [], 0, len(body)
    paren = 0
    while i < n:
        c = body[i]
        if c == "(":
            paren += 1
        elif c == ")":
            paren -= 1
        if c == "{" and paren == 0:
            depth, j = 1, i + 1
            while depth:
                depth += {"{": 1, "}": -1}.get(body[j], 0)
                j += 1
            head = "".join(cur).strip()
            bare = re.sub(r"^((public|private|protected)\s*:\s*)+", "", head)
            inner = body[i + 1:j - 1]
            k = j
            while k < n and body[k].isspace():
                k += 1
            if re.match(r"^(class|struct|enum)\b", bare):
                # a type: its block, then up to ';'
                end = body.index(";", j)
                out.append((head, inner))
                i = end + 1
            elif "(" in head or head.endswith(")") or "operator" in head:
                out.append((head, None))  # function with an inline body
                i = j
                if i < n and body[i:].lstrip().startswith(";"):
                    i = body.index(";", i) + 1
            else:  # brace initializer of a data member: part of the statement
                cur.append(body[i:j])
                i = j
                continue
            cur = []
            continue
        if c == ";" and paren == 0:
            out.append(("".join(cur).strip(), None))
            cur = []
        else:
            cur.append(c)
        i += 1
    return out


def members(kind, name, inner):
    """Public members of a class/struct body: dicts with kind, name, and flags."""
    access = "public" if kind == "struct" else "private"
    found = []
    for text, block in statements(inner):
        for label in ("public", "private", "protected"):
            if re.match(rf"^{label}\s*:", text):
                access = label
                text = re.sub(rf"^{label}\s*:", "", text).strip()
        # labels may precede the statement inside the same text chunk
        while True:
            m = re.match(r"^(public|private|protected)\s*:\s*", text)
            if not m:
                break
            access, text = m.group(1), text[m.end():]
        if access != "public" or not text:
            continue
        if block is not None:
            m = re.match(r"^enum\s+(class\s+)?(\w+)", text)
            if m:
                values = [v.split("=")[0].strip() for v in block.split(",") if v.strip()]
                found.append({"kind": "enum", "name": m.group(2), "values": values})
            continue
        if re.match(r"^(using|friend|typedef|template)\b", text):
            continue
        paren, equal = text.find("("), text.find("=")
        if paren >= 0 and (equal < 0 or paren < equal):
            head = text[:paren].rstrip()
            fname = re.findall(r"[~\w]+$", head)
            fname = fname[0] if fname else ""
            if not fname or fname.startswith("~") or "operator" in head or re.search(r"=\s*delete", text):
                continue
            depth, close = 0, paren
            for close in range(paren, len(text)):  # the parenthesis that closes the parameters
                depth += {"(": 1, ")": -1}.get(text[close], 0)
                if depth == 0:
                    break
            args = text[paren + 1:close].strip()
            words = re.findall(r"\w+", head)
            found.append({"kind": "ctor" if fname == name else "function", "name": fname,
                          "static": "static" in words, "const": re.match(r"\s*const\b", text[close + 1:]) is not None,
                          "void": bool(words) and words[0] in ("void",) or (len(words) > 1 and words[-2] == "void"),
                          "args": args, "text": text})
        else:
            for part in re.split(r",(?![^<]*>)", re.split(r"=", text, maxsplit=1)[0] if text.count("=") <= 1 else text):
                pass
            decls = [d for d in re.split(r",\s*(?=\w+\s*(?:=|$))", text)]
            first = re.split(r"[={\[]", decls[0])[0].split()
            static = "static" in first
            for k, d in enumerate(decls):
                words = re.split(r"[={\[]", d)[0].split()
                if words and "operator" not in d:
                    found.append({"kind": "data", "name": words[-1].strip("*&"), "static": static, "text": text})
    return found


def api(header: Path):
    text = strip_comments(header.read_text())
    m = re.search(r"namespace\s+visp_active\s*\{", text)
    body_start = m.end()
    depth, j = 1, body_start
    while depth:
        depth += {"{": 1, "}": -1}.get(text[j], 0)
        j += 1
    ns = text[body_start:j - 1]
    classes, functions, enums = {}, [], {}
    for head, block in statements(ns):
        mm = re.match(r"^(class|struct)\s+(\w+)", head)
        if mm and block is not None:
            classes[mm.group(2)] = members(mm.group(1), mm.group(2), block)
            continue
        mm = re.match(r"^enum\s+(class\s+)?(\w+)", head)
        if mm and block is not None:
            enums[mm.group(2)] = [v.split("=")[0].strip() for v in block.split(",") if v.strip()]
            continue
        if "(" in head and block is None and not head.startswith(("class", "struct", "using", "namespace")):
            fname = head.split("(")[0].split()[-1]
            functions.append(fname)
    return classes, functions, enums



FRAME_NAME = re.compile(r"^(c|cd|f|o|e|w)M(o|c|e|f)$")  # ViSP's pose names (cMo, cdMo, fMo) stay as they are


def snake(name: str) -> str:
    if FRAME_NAME.match(name):
        return name
    name = re.sub(r"(?<=[A-Za-z])(\d+[a-z])", r"_\1", name)  # a number with its unit: tNu1pct -> t_nu_1pct
    return re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", name).lower()


def upper(name: str) -> str:
    return snake(name).upper()


def expected_bindings():
    """(python module, owner name or None, python name, what it must be, C++ name) per public member."""
    out = []
    for module in MODULES:
        for header in sorted((ROOT / "visp_active" / module / "include").rglob("*.h")):
            classes, functions, enums = api(header)
            py = f"visp_active._{module}"
            for enum, values in enums.items():
                out += [(py, enum, upper(v), "enum value", f"{enum}::{v}") for v in values]
            out += [(py, None, snake(f), "function", f) for f in dict.fromkeys(functions)]
            for cls, found in classes.items():
                out.append((py, None, cls, "class", cls))
                getters = {m["name"] for m in found if m["kind"] == "function" and m["const"] and not m["args"]
                           and not m["void"] and not m["static"]}
                seen = set()
                for m in found:
                    key = (m["kind"], m["name"])
                    if m["kind"] == "ctor" or key in seen:
                        continue
                    seen.add(key)
                    if m["name"] in getters:  # overloads: the getter's out-parameter form is the same property
                        m = {**m, "const": True, "args": "", "void": False}
                    cpp = f"{cls}::{m['name']}"
                    if m["kind"] == "enum":
                        out.append((py, cls, m["name"], "class", cpp))
                        out += [(py, f"{cls}.{m['name']}", upper(v), "enum value", f"{cpp}::{v}") for v in m["values"]]
                    elif m["kind"] == "data":
                        if m["static"]:  # constants: kMaxSteps -> MAX_STEPS
                            out.append((py, cls, upper(m["name"][1:]), "constant", cpp))
                        else:
                            out.append((py, cls, snake(m["name"]), "attribute", cpp))
                    elif m["static"]:
                        out.append((py, cls, snake(m["name"]), "static method", cpp))
                    elif m["const"] and not m["args"] and not m["void"]:
                        out.append((py, cls, snake(m["name"]), "property", cpp))
                    else:
                        out.append((py, cls, snake(m["name"]), "method", cpp))
    return out


def _lookup(module, owner):
    obj = module
    for part in owner.split(".") if owner else ():
        obj = getattr(obj, part, None)
        if obj is None:
            return None
    return obj


def _is(kind, owner, name) -> bool:
    if not hasattr(owner, name):
        return False
    raw = inspect.getattr_static(owner, name)
    if kind == "property":
        return isinstance(raw, property) and raw.fset is None
    if kind == "attribute":
        return isinstance(raw, property)
    if kind == "method":
        return callable(raw) and not isinstance(raw, (property, staticmethod))
    if kind == "static method":
        return isinstance(raw, staticmethod)
    return True


def gaps():
    missing = {}
    for py, owner, name, kind, cpp in expected_bindings():
        module = importlib.import_module(py)
        target = _lookup(module, owner)
        if target is None or not _is(kind, target, name):
            where = f"{py[len('visp_active.'):]}.{owner + '.' if owner else ''}{name}"
            missing[cpp] = f"{where} ({kind})"
    return missing


def test_every_public_cpp_member_is_bound_by_the_naming_rule():
    missing = {cpp: want for cpp, want in gaps().items() if cpp not in LEFT_OUT}
    assert not missing, "bind these (or list them in LEFT_OUT with why):\n" + "\n".join(
        f"  {cpp} -> {want}" for cpp, want in sorted(missing.items()))


def test_every_entry_left_out_is_still_a_gap():
    current = gaps()
    stale = sorted(set(LEFT_OUT) - set(current))
    assert not stale, f"bound now or gone from the headers, remove from LEFT_OUT: {stale}"


def test_the_parser_sees_the_members_it_must():
    # The check is only as good as its parser: members of every kind, known to exist, are found.
    found = {(owner, name, kind) for _, owner, name, kind, _ in expected_bindings()}
    for item in [("ActiveServo", "predicted_features", "property"), ("ActiveServo", "update", "method"),
                 ("ServoSettings", "nu_switch", "attribute"), ("Viper850Robot", "solve_joints", "static method"),
                 ("ServoStatus", "TARGET_LOST", "enum value"), ("ActivationCriterion.Mode", "EXCITATION", "enum value"),
                 (None, "servo_status_name", "function"), ("Robot", "cMo", "property"), ("Scenario", "MAX_STEPS", "constant")]:
        assert item in found, item


_CHECKS = "internal argument checks the C++ classes share; Python gets their ValueError messages"
_STATE = "the observer's state as a flat vector is ActiveServo's history (late measurements); Python sets no state"
_ACCUMULATE = "CaseSimulation accumulates the metrics at each step; Python reads the finished ones"
LEFT_OUT = {
    "SfmModel::checkSizes": _CHECKS,
    "Observer::stateSize": _STATE, "Observer::copyState": _STATE, "Observer::setState": _STATE,
    "CaseMetrics::add": _ACCUMULATE, "CaseMetrics::reserve": _ACCUMULATE, "CaseMetrics::finish": _ACCUMULATE,
    "CameraSettings::parameters": "ViSP's vpCameraParameters has no Python type here: px, py, u0, v0 are the fields",
    "CaseLog::size": "len(log), Python's spelling of a size",
    "ReplayLog::size": "len(log), Python's spelling of a size",
    "Sequence::readFrameImage": "a C++ decoder's hook: the path it gets is an open descriptor's, valid only in the "
                                "call; Python's replay reads the images through SequenceReplay",
}


def test_members_bound_for_the_mirror_give_what_their_cpp_gives():
    import numpy as np

    import visp_active as va

    sc = va.Scenario()
    sensor = va.GeometricSensor(sc, 30)
    s, _ = sc.project(sc.cMo)
    np.testing.assert_array_equal(sensor.measure(sc.cMo), s)  # exact features: the projection itself
    assert sensor.frame_due(0, sc.dt) and not sensor.frame_due(1, sc.dt), "30 Hz: step 0 yes, step 1 (1 ms) no"
    assert va.SfmModel.point_count(s) == 4
    L = va.InteractionMatrix.compute(s, np.full(4, 2.0))
    P = va.SecondOrderIbvs.freed_projector(L, 2)
    np.testing.assert_allclose(P @ P, P, atol=1e-12)  # a projector, onto two directions
    assert np.linalg.matrix_rank(P, tol=1e-9) == 2
    np.testing.assert_array_equal(sc.seen_from(sc.cMo, 0.0), sc.cMo)  # the target never moves by default
    assert not sc.displaced_at(1e9) and sc.MAX_POINTS == 10000
    phases = va.SwitchingPhases(sc)  # a Scenario is a ServoSettings
    assert (phases.nu_switch, phases.align_ratio, phases.nu_floor, phases.align_when_inactive) == (
        sc.nu_switch, sc.align_ratio, sc.nu_floor, sc.align_when_inactive)
    e, e_dot = np.array([1.0, 0, 0, 0]), np.array([0.0, 1, 0, 0])
    assert va.AlignmentTask.perpendicular_error_norm(e, e_dot) == np.linalg.norm(
        va.AlignmentTask.perpendicular_error(e, e_dot))


def test_an_image_sensor_shows_its_corners_and_window():
    import numpy as np

    import visp_active as va
    from visp_active.config import load_config

    config = load_config(mode="image")
    sensor = va.ImageSensor(config.image, config.scenario.camera, config.scenario.points)
    s = sensor.measure(config.scenario.cMo)
    assert s is not None and sensor.corners.shape == (4, 2)
    cam = config.scenario.camera
    np.testing.assert_allclose(sensor.corners[:, 0], cam.px * s[0::2] + cam.u0)  # the same corners, in pixels
    assert sensor.window is None
    sensor.predict(s)
    u_min, v_min, u_max, v_max = sensor.window
    assert u_min < sensor.corners[:, 0].min() and u_max > sensor.corners[:, 0].max()
    assert sensor.scene().camera.width == cam.width and sensor.settings.rate == config.image.rate
