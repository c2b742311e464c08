"""Configuration: data/paper.toml is the C++ default; bad files get errors naming file and key."""
from pathlib import Path

import numpy as np
import pytest

from visp_active import ConfigError, Scenario, load_config, load_scenario, scenario_to_toml
from visp_active.config import KEYS, Config, _owner

PAPER_TOML = Path(__file__).resolve().parents[2] / "data" / "paper.toml"


def _field(sc: Scenario, attribute: str):
    owner, name = _owner(Config(sc, None), "scenario", attribute)
    return getattr(owner, name)


def _same(a: Scenario, b: Scenario):
    for key, (obj, attribute, _, _) in KEYS.items():
        if obj != "scenario":
            continue
        x, y = _field(a, attribute), _field(b, attribute)
        if isinstance(x, np.ndarray):
            np.testing.assert_allclose(x, y, atol=1e-12, err_msg=key)  # theta-u round trip in doubles
        else:
            assert x == y or (x != x and y != y), key  # NaN: an optional time left out


def test_paper_toml_is_the_cpp_default():
    _same(load_scenario(PAPER_TOML), Scenario())
    assert scenario_to_toml(Scenario(), load_config(PAPER_TOML).image) == scenario_to_toml(
        Scenario(), load_config().image), "image-mode keys of data/paper.toml differ from the C++ defaults"


def _settable(obj, prefix=""):
    """Dotted names of the settable fields of obj, nested settings structs walked into."""
    names = set()
    for name in dir(type(obj)):
        attr = getattr(type(obj), name)
        if name.startswith("_") or not isinstance(attr, property) or attr.fset is None:
            continue
        value = getattr(obj, name)
        if type(value).__module__.startswith("visp_active") and hasattr(value, "validate"):
            names |= _settable(value, f"{prefix}{name}.")
        else:
            names.add(prefix + name)
    return names


def test_every_scenario_field_has_a_key():
    assert _settable(Scenario()) == {attribute for obj, attribute, _, _ in KEYS.values() if obj == "scenario"}


def test_round_trip(tmp_path):
    sc = load_scenario(initial_pose=[0.02, 0.01, 0.7, 5, -10, 40])
    sc.alpha = 321.0
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(sc))
    _same(load_scenario(path), sc)


def test_partial_file_keeps_the_other_defaults(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[control]\nkp = 2.5\n")
    sc = load_scenario(path)
    assert sc.kp == 2.5 and sc.kv == Scenario().kv


@pytest.mark.parametrize(
    "text, key",
    [
        ("[control]\nkq = 1\n", "control.kq"),
        ("[control]\nkp = -4\n", "control.kp"),
        ("[control]\nkp = 'fast'\n", "control.kp"),
        ("[simulation]\ndt = 0\n", "simulation.dt"),
        ("[observer]\nalpha = -500\n", "observer.alpha"),
        ("[target]\npoints = [[0, 0, 0], [0.1, 0, 0]]\n", "target.points"),
        ("[target]\npoints = [[0, 0], [0.1, 0], [0, 1]]\n", "target.points"),
        ("[poses]\ninitial = [0, 0, -0.5, 0, 0, 0]\n", "poses.initial"),
        ("[poses]\ninitial = [0, 0, 0.5]\n", "poses.initial"),
        ("[active]\nactivation = 'sometimes'\n", "active.activation"),
        ("control = 3\n", "control"),
    ],
)
def test_bad_values_name_file_and_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert str(path) in str(err.value) and key in str(err.value)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_scenario(tmp_path / "absent.toml")
    path = tmp_path / "broken.toml"
    path.write_text("[control\nkp = 1")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_scenario(path)
    with pytest.raises(ConfigError, match="--initial-pose"):
        load_scenario(initial_pose=[0, 0, 0.5, 0, 0])


def test_scenario_setters_reject_bad_arrays():
    sc = Scenario()
    with pytest.raises(ValueError, match="4x4"):
        sc.cMo = np.eye(3)
    with pytest.raises(ValueError, match="rigid"):
        sc.cMo = np.ones((4, 4))
    with pytest.raises(ValueError, match="2-D"):
        sc.points = np.zeros(3)


def test_a_recordings_servo_keys_are_the_configurations_keys_of_servo_settings():
    """ServoSettings.key_values (what a recording's [servo] holds, written and read in C++) names
    each field of ServoSettings by its data/paper.toml key, as config.KEYS does: every field but the
    camera and dt (the recording's header has them), each once, with the value KEYS would write."""
    from visp_active import ServoSettings
    from visp_active.config import KEYS

    settings = ServoSettings()
    settings.kp, settings.align_when_inactive = 2.5, True
    values = settings.key_values
    fields = {name for name in dir(settings)
              if not name.startswith("_") and not callable(getattr(settings, name))} - {"camera", "dt", "key_values"}
    assert sorted(KEYS[key][1] for key in values) == sorted(fields)
    for key, value in values.items():
        _, attribute, _, show = KEYS[key]
        assert show(getattr(settings, attribute)) == value, key
