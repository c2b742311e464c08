"""One source of truth for every default: the settings structs (ServoSettings, RobotSettings,
Scenario, ImageSettings and its parts) hold them, data/paper.toml restates them for users (checked
in test_config.py), and nothing else may: the bindings' argument defaults are the C++ headers',
and no other header, binding or Python module states a default number of its own."""
import importlib
import re
from pathlib import Path

from test_bindings_mirror import MODULES, ROOT, _lookup, api, snake

SETTINGS_HEADERS = {"ServoSettings.h", "Robot.h", "Scenario.h", "ImageSensor.h", "TagScene.h", "TagDetector.h"}


def _split(params: str) -> list[str]:
    """Top-level comma-separated parts (commas inside <>, (), [] belong to their part)."""
    parts, depth, cur = [], 0, ""
    for c in params:
        depth += c in "<([" and 1 or 0
        depth -= c in ">)]" and 1 or 0
        if c == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += c
    return [p for p in parts + [cur.strip()] if p]


def _value(text: str):
    text = text.strip()
    if text in ("true", "True"):
        return True
    if text in ("false", "False"):
        return False
    if text in ("nullptr", "None"):
        return None
    try:
        return float(text.rstrip("f"))
    except ValueError:
        return text  # an object (ImageFaults()): compared only as "there is a default"


def cpp_defaults():
    """(module, class, member or '__init__', param) -> default, for every defaulted C++ parameter."""
    out = {}
    for module in MODULES:
        for header in sorted((ROOT / "visp_active" / module / "include").rglob("*.h")):
            classes, _, _ = api(header)
            for cls, members in classes.items():
                for m in members:
                    if m["kind"] not in ("function", "ctor") or "=" not in m["args"]:
                        continue
                    member = "__init__" if m["kind"] == "ctor" else snake(m["name"])
                    for p in _split(m["args"]):
                        if "=" in p:
                            name, default = p.split("=", 1)
                            out[(module, cls, member, snake(name.split()[-1].strip("&*")))] = _value(default)
    return out


def python_signatures(module: str, cls: str, member: str) -> list[dict]:
    """The parameters (name -> default text or None) of each overload the binding declares."""
    owner = _lookup(importlib.import_module(f"visp_active._{module}"), cls)
    function = getattr(owner, member, None) if owner is not None else None
    doc = getattr(getattr(function, "__wrapped__", function), "__doc__", None) or ""
    out = []
    for match in re.finditer(rf"{member}\((.*?)\) ->", doc):
        params = {}
        for p in _split(match.group(1)):
            name, _, rest = p.partition(":")
            params[name.strip()] = rest.split("=", 1)[1].strip() if "=" in rest else None
        out.append(params)
    return out


def test_binding_defaults_are_the_cpp_defaults():
    wrong = []
    for (module, cls, member, param), default in cpp_defaults().items():
        for params in python_signatures(module, cls, member):
            if param not in params:
                continue  # another overload
            mine = params[param]
            if mine is None:
                wrong.append(f"{cls}.{member}({param}): C++ defaults it to {default!r}, Python requires it")
            elif not isinstance(default, str) and _value(mine) != default:
                wrong.append(f"{cls}.{member}({param}): C++ default {default!r}, Python {mine}")
    assert not wrong, "\n".join(wrong)


def test_the_check_sees_defaulted_parameters():
    found = cpp_defaults()
    assert found[("core", "ActiveCost", "__init__", "k_e")] == 0
    assert found[("simulation", "GeometricSensor", "__init__", "rate")] == 0
    assert python_signatures("core", "ActiveCost", "__init__")[0]["k_e"] == "0.0"


DEFAULT_NUMBER = re.compile(r"\(default:? [-+]?\d|default [-+]?\d|defaults? to [-+]?\d|= [-+]?\d[\d.e-]* by default")


def test_no_header_binding_or_module_restates_a_default_number():
    # "(default 0.02)" in a class's doc is the copy that went stale when ServoSettings changed; the
    # settings headers are where the numbers live (the //!< comment beside each field).
    stated = []
    # In Python, only beside a configuration key: the CLI's own options (bench --repeats) have
    # their defaults where argparse declares them.
    from visp_active.config import KEYS

    key = re.compile("|".join(re.escape(k) for k in KEYS))
    cpp = [p for m in MODULES for p in (ROOT / "visp_active" / m / "include").rglob("*.h")
           if p.name not in SETTINGS_HEADERS] + list((ROOT / "python" / "src").rglob("*.cpp"))
    for path in cpp + list((ROOT / "python" / "visp_active").glob("*.py")):
        for k, line in enumerate(path.read_text().splitlines(), 1):
            if DEFAULT_NUMBER.search(line) and (path in cpp or key.search(line)):
                stated.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not stated, "refer to the settings field instead of its number:\n" + "\n".join(stated)
