"""The robots: the free camera and ViSP's Viper 850 eye-in-hand, from Python and the command line."""
import json

import numpy as np
import pytest

from visp_active import (ActiveServo, Afma6Robot, Case, CaseSimulation, ControlLaw, DepthSource, FreeCamera,
                         RobotKind, Scenario, Viper850Robot, load_config, make_robot)
from visp_active.cli import main
from visp_active.config import config_items

FILES = ("scenario.toml", "metrics.json", "cases.csv", "fig1.png")


@pytest.fixture(scope="module")
def viper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("viper")
    code = main(["paper", "--robot", "viper850", "--out", str(out)])
    return code, out, json.loads((out / "metrics.json").read_text())


def test_viper850_from_the_default_scenario_converges(viper_run):
    code, out, doc = viper_run
    assert code == 0 and doc["robot"] == "viper850"
    for case in "134":
        m = doc["cases"][case]
        assert m["status"] == "completed", m["message"]
        assert m["nu_final"] <= 1e-4 * m["nu0"], case
    for m in doc["cases"].values():
        assert m["robot"] == "viper850" and 0 < m["joint_margin_min_deg"] < 180 and 1 <= m["joint_margin_joint"] <= 6
    assert "[robot]" in (out / "scenario.toml").read_text() and 'kind = "viper850"' in (out / "scenario.toml").read_text()


def test_a_pose_that_drives_a_joint_into_its_limit_holds_the_arm_short_of_it(tmp_path, capsys):
    # Half a turn about the optical axis: joint 5 is driven towards its 120 deg limit on the way.
    # The servo knows the arm's limits (Viper850Robot.motion_limits): no margin may fall faster
    # than active.limit_rate times itself, so every case holds the arm short of the limit, completed
    # without converging, instead of running into it.
    out = tmp_path / "limit"
    assert main(["paper", "--robot", "viper850", "--out", str(out), "--initial-pose", "0", "0", "0.6", "0", "0",
                 "170"]) == 1
    doc = json.loads((out / "metrics.json").read_text())
    for m in doc["cases"].values():
        assert m["status"] == "completed" and not m["converged"], m
        assert m["joint_margin_joint"] == 5 and m["joint_margin_min_deg"] > 0, m
    assert min(m["joint_margin_min_deg"] for m in doc["cases"].values()) < 1, "held at the edge of the limit"
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    assert "did not converge" in capsys.readouterr().err


def test_an_unreachable_initial_pose_is_an_outcome_not_an_error(tmp_path, capsys):
    # 2.5 m away is out of the arm's reach: every case ends "unreachable" with the reason, the files
    # are written, and the exit status is that of a named outcome.
    out = tmp_path / "far"
    assert main(["paper", "--robot", "viper850", "--out", str(out), "--initial-pose", "0", "0", "2.5", "0", "0",
                 "0"]) == 1
    doc = json.loads((out / "metrics.json").read_text())
    for m in doc["cases"].values():
        assert m["status"] == "unreachable" and "cannot reach" in m["message"], m
    assert "unreachable" in capsys.readouterr().err


def test_free_camera_is_the_default_and_keeps_the_cases_numbers(paper):
    sc = Scenario()
    assert sc.robot.kind == RobotKind.FREE_CAMERA
    log = CaseSimulation(sc, Case.CONSTANT, None, FreeCamera(sc.cMo)).run()
    np.testing.assert_array_equal(log.nu, paper.results[3].nu)
    assert log.robot == "free_camera" and log.joints.shape == (0, 6)


def test_viper850_from_python():
    config = load_config(robot="viper850")
    robot = make_robot(config.scenario.robot, config.scenario.cMo)
    assert isinstance(robot, Viper850Robot) and robot.name == "viper850"
    np.testing.assert_allclose(robot.cMo, config.scenario.cMo, atol=1e-9)
    q0 = robot.joint_positions
    assert np.all(q0 > robot.joint_min) and np.all(q0 < robot.joint_max)
    robot.set_velocity(np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.1]))
    robot.move(0.01)
    assert robot.status == "ok" and not np.allclose(robot.joint_positions, q0)
    with pytest.raises(ValueError, match="6"):
        robot.set_velocity(np.zeros(3))
    home = Viper850Robot.home_joints()
    np.testing.assert_allclose(np.degrees(home), [0, -105, 220, 0, 30, 0])


def test_robot_keys_are_checked(tmp_path):
    for text, key in [('[robot]\nkind = "hexapod"\n', "robot.kind"), ("[robot]\njoints_deg = [1, 2]\n", "robot.joints_deg"),
                      ("[robot]\nmax_joint_speed_deg = -1\n", "robot.max_joint_speed_deg"),
                      ("[robot]\nmax_prismatic_speed = 0\n", "robot.max_prismatic_speed"),
                      ("[robot]\nmax_translation_speed = -0.2\n", "robot.max_translation_speed"),
                      ('[robot]\nkind = "afma6"\njoints_deg = [0, 0, 0, 0, 45, 0]\n', "robot.joints_deg"),
                      ("[robot]\ntarget = [1, 2]\n", "robot.target")]:
        path = tmp_path / "bad.toml"
        path.write_text(text)
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            load_config(path)


def test_degrees_in_the_file_are_radians_in_robot_settings():
    config = load_config({"robot": {"joints_deg": [0.0, -105.0, 220.0, 0.0, 30.0, 0.0], "max_joint_speed_deg": 30.0}})
    robot = config.scenario.robot
    np.testing.assert_array_equal(robot.joints, np.radians([0.0, -105.0, 220.0, 0.0, 30.0, 0.0]))
    assert robot.max_joint_speed == np.radians(30.0)
    items = config_items(config.scenario)  # written back in degrees, read back to the same radians
    assert load_config(items).scenario.robot.max_joint_speed == robot.max_joint_speed
    for old, new in (("joints", "joints_deg"), ("max_joint_speed", "max_joint_speed_deg")):
        with pytest.raises(ValueError, match=f"'robot.{old}' is now 'robot.{new}'"):
            load_config({"robot": {old: 1.0}})


def test_afma6_from_the_default_scenario_converges():
    """ViSP's Afma6 gantry: its default target puts the default desired pose at Afma6Robot's home
    joints; every case converges from the default initial pose, case 1 with the bounded excitation
    planned within its joint speeds (prismatic in m/s, revolute in rad/s) and singularity."""
    config = load_config({"robot.kind": "afma6"})
    robot = make_robot(config.scenario.robot, config.scenario.cMo)
    assert isinstance(robot, Afma6Robot) and robot.name == "afma6"
    np.testing.assert_allclose(robot.cMo, config.scenario.cMo, atol=1e-9)
    np.testing.assert_array_equal(robot.joint_speed_limits, [0.2, 0.2, 0.2] + [config.scenario.robot.max_joint_speed] * 3)
    np.testing.assert_allclose(config.scenario.robot.target_pose, Afma6Robot.default_target())
    for case in (Case.ACTIVE, Case.TRUTH):
        log = CaseSimulation(config.scenario, case).run()
        m = log.metrics
        assert log.status == "completed" and m.nu_final <= 1e-4 * m.nu0, (case, log.message)
        if case == Case.ACTIVE:
            assert m.bounded_periods > 0 and m.excitation_fallbacks == 0, (m.bounded_periods, m.excitation_fallbacks)


def test_the_target_is_the_arms_own_unless_given():
    """robot.target = [] (the default): the arm's own, Viper850Robot.default_target() or
    Afma6Robot.default_target(); a pose given is taken as it is, and written back."""
    config = load_config({"robot.kind": "viper850"})
    assert config.scenario.robot.target is None
    np.testing.assert_array_equal(config.scenario.robot.target_pose, Viper850Robot.default_target())
    given = [0.85, 0.1, 0.06, -107.9, 107.9, -33.0]
    moved = load_config({"robot.kind": "viper850", "robot.target": given})
    np.testing.assert_allclose(config_items(moved.scenario)["robot.target"], given, atol=1e-9)
    assert config_items(config.scenario)["robot.target"] == []


def test_visps_per_axis_bounds_bound_the_arms_twist_and_the_servo_plans_within_them():
    """robot.max_translation_speed 0.2 and max_rotation_speed 0.7, ViSP's own: they reach the servo
    through the arm's motion limits, so its commands keep every |v_i| <= 0.2 m/s and |w_i| <= 0.7
    rad/s (the arm does not have to cut them), and the twist the Viper executes does too; the run
    converges. Tolerance: the rounding of the projection (1e-12 relative)."""
    config = load_config({"robot.kind": "viper850", "robot.max_translation_speed": 0.2, "robot.max_rotation_speed": 0.7})
    sc = config.scenario
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    robot = make_robot(sc.robot, sc.cMo)
    fastest = 0.0
    for k in range(3000):
        s, _ = sc.project(robot.cMo)
        servo.set_motion_limits(robot.motion_limits())
        command = servo.update(s, k * sc.dt, robot.velocity)
        assert np.abs(command[:3]).max() <= 0.2 * (1 + 1e-12) and np.abs(command[3:]).max() <= 0.7 * (1 + 1e-12), k
        fastest = max(fastest, np.abs(command[:3]).max())
        robot.move(sc.dt)
        robot.set_velocity(command)
        assert np.abs(robot.velocity[:3]).max() <= 0.2 * (1 + 1e-12)
    assert fastest > 0.19 and servo.bounded_periods > 1000, "the bound was reached, the excitation planned within it"
    log = CaseSimulation(sc, Case.ACTIVE).run()
    assert log.status == "completed" and log.metrics.nu_final <= 1e-4 * log.metrics.nu0, log.message


def _viper_excitation(excitation: str):
    """Case 1 on the Viper's default scenario for 0.8 s: the largest share of a joint speed bound
    any command used, the periods at the bound, and the median lateral speed from 0.3 s (the
    orbit's speed reached) while the optimisation is on."""
    sc = load_config({"robot.kind": "viper850", "active.excitation": excitation}).scenario
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    robot = make_robot(sc.robot, sc.cMo)
    most, at_limit, lateral = 0.0, 0, []
    for k in range(800):
        s, _ = sc.project(robot.cMo)
        limits = robot.motion_limits()
        servo.set_motion_limits(limits)
        command = servo.update(s, k * sc.dt, robot.velocity)
        use = float((np.abs(np.asarray(limits.rates) @ command) / np.asarray(limits.rate_bound)).max())
        most, at_limit = max(most, use), at_limit + (use > 0.999)
        if k > 300 and servo.active:
            lateral.append(np.hypot(command[0], command[1]))
        robot.move(sc.dt)
        robot.set_velocity(command)
    return most, at_limit, float(np.median(lateral))


def test_on_the_viper_the_excitation_is_planned_within_the_joint_box():
    """The bounded excitation plans on the arm's own bounds (its motion limits): its commands keep
    every joint speed within the box (to the rounding of the projection, 1e-9), the orbit runs at
    the box for most of the excitation, and its lateral speed, the excitation of every point, is
    at least 15 % above the gradient excitation's, the free camera's method cut to the box after
    (measured 0.32 against 0.26 m/s)."""
    most, at_limit, lateral = _viper_excitation("bounded")
    assert most <= 1 + 1e-9 and at_limit > 500, (most, at_limit)
    _, _, cut = _viper_excitation("gradient")
    assert lateral >= 1.15 * cut, (lateral, cut)
