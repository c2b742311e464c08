"""ActiveServo from Python: the bindings mirror the C++ class, and a Python loop reproduces the C++ one."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from visp_active import (ActiveServo, Case, CaseSimulation, ControlLaw, DepthSource, FreeCamera, MotionLimits,
                         PaperExperiment, Phase, Scenario, ServoSettings, ServoStatus, case_depth_source, case_law,
                         load_config, servo_status_name)

EXAMPLES = os.environ.get("VISP_ACTIVE_EXAMPLES")


def python_loop(scenario: Scenario, case: Case):
    """sensor (exact projection) -> ActiveServo -> FreeCamera, written in Python: rows of t, cMo
    (metres, theta-u radians), u, nu, |z| as the example's CSV, and chi_hat."""
    s_star, chi_star = scenario.project(scenario.cdMo)
    servo = ActiveServo(s_star, chi_star, case_law(case), case_depth_source(case), scenario)
    camera = FreeCamera(scenario.cMo)
    rows, chi_hat = [], []
    for k in range(round(scenario.duration / scenario.dt) + 1):
        cMo = camera.cMo
        s, chi = scenario.project(cMo)
        servo.set_true_depths(chi)
        u = camera.velocity
        servo.update(s, k * scenario.dt, u)
        pose = Scenario.pose_to_degrees(cMo)
        pose[3:] = np.radians(pose[3:])
        rows.append(np.r_[k * scenario.dt, pose, u, servo.nu, np.linalg.norm(chi - servo.chi_hat)])
        chi_hat.append(servo.chi_hat)
        camera.move(scenario.dt)
        camera.set_velocity(servo.command)
    return np.array(rows), np.array(chi_hat)


@pytest.mark.parametrize("case", [Case.ACTIVE, Case.TRUTH])
def test_python_loop_is_case_simulation(case):
    sc = Scenario()
    sc.duration = 2.0
    log = CaseSimulation(sc, case).run()
    rows, chi_hat = python_loop(sc, case)
    np.testing.assert_array_equal(rows[:, 7:13], log.u)  # the same operations in the same order: bit for bit
    np.testing.assert_array_equal(chi_hat, log.chi_hat)


@pytest.mark.skipif(not EXAMPLES, reason="`make test` builds examples/servo-camera and sets VISP_ACTIVE_EXAMPLES")
def test_python_loop_follows_the_cpp_example(tmp_path):
    """examples/servo-camera (ViSP's vpSimulatorCamera, vpFeaturePoint, ActiveServo) against the
    same loop in Python with FreeCamera: the two integrate the pose differently (wMc <- wMc exp(u dt)
    and cMo <- exp(u dt)^-1 cMo), equal in exact arithmetic, so they may differ by rounding only:
    1e-9 of each quantity's range over the run."""
    csv = tmp_path / "trajectory.csv"
    proc = subprocess.run([Path(EXAMPLES) / "servo-camera" / "servo-camera", "--csv", csv], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    cpp = np.loadtxt(csv, delimiter=",", skiprows=1)
    py, _ = python_loop(Scenario(), Case.ACTIVE)
    assert py.shape == cpp.shape
    scale = np.abs(cpp).max(axis=0)
    worst = (np.abs(py - cpp) / scale).max(axis=0)
    assert np.all(worst <= 1e-9), worst


def test_servo_queries_and_errors():
    sc = Scenario()
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, ServoSettings())
    s, _ = sc.project(sc.cMo)
    command = servo.update(s, 0.0, np.zeros(6))
    np.testing.assert_array_equal(command, servo.command)
    assert servo.phase == Phase.NORM and servo.active and servo.measured and not servo.braking
    np.testing.assert_allclose(servo.error, s - s_star)
    assert servo.nu == pytest.approx(np.linalg.norm(s - s_star))
    assert servo.observer is not None and servo.observer.point_count == 4
    np.testing.assert_array_equal(servo.chi_hat, np.full(4, sc.chi_hat0))
    with pytest.raises(ValueError, match="observer"):
        ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.CONSTANT)
    with pytest.raises(ValueError, match="entries"):
        servo.update(s[:6], 0.001, np.zeros(6))
    with pytest.raises(ValueError, match="6 entries"):
        servo.update(np.zeros(5))
    truth = ActiveServo(s_star, chi_star, ControlLaw.CLASSICAL, DepthSource.EXTERNAL)
    with pytest.raises(RuntimeError, match="set_true_depths|setTrueDepths"):
        truth.update(s, 0.0, np.zeros(6))


def _open_loop(steps: int):
    """A fixed twist sequence and the exact features of the default target seen from a free camera moved by it."""
    sc = Scenario()
    camera = FreeCamera(sc.cMo)
    s, u = [], []
    for k in range(steps):
        twist = 0.05 * np.sin(0.01 * k + np.arange(6))
        twist[0] += 0.1
        camera.set_velocity(twist)
        s.append(sc.project(camera.cMo)[0])
        u.append(camera.velocity.copy())
        camera.move(sc.dt)
    return sc, s, u


def test_a_late_frame_is_used_at_its_stamp():
    """The frame exposed at step 50 given at step 83 leaves the estimate the on-time frame leaves
    (the C++ test's twin; rounding of the carried features, 1e-12)."""
    sc, s, u = _open_loop(90)
    s_star, chi_star = sc.project(sc.cdMo)
    on_time, late = (ActiveServo(s_star, chi_star, ControlLaw.CLASSICAL, DepthSource.OBSERVER, sc) for _ in range(2))
    for servo in (on_time, late):
        servo.set_measurement_period(1 / 30)
        servo.update(s[0], 0.0, u[0])
    for k in range(1, 84):
        on_time.update(s[50], 50 * sc.dt, u[k]) if k == 50 else on_time.update(u[k])
        late.update(s[50], 50 * sc.dt, u[k]) if k == 83 else late.update(u[k])
    np.testing.assert_allclose(late.chi_hat, on_time.chi_hat, rtol=0, atol=1e-12)
    np.testing.assert_allclose(late.features, on_time.features, rtol=0, atol=1e-12)
    assert not np.allclose(late.chi_hat, sc.chi_hat0), "the frame moved the estimate"


def test_refused_stamps_name_the_times_and_change_nothing():
    sc, s, u = _open_loop(210)
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    for k in range(200):
        servo.update(s[k], k * sc.dt, u[k])
    before = servo.command.copy(), servo.periods
    with pytest.raises(ValueError, match=r"later than now \(0\.2 s"):
        servo.update(s[200], 0.25, u[200])
    with pytest.raises(ValueError, match="not after the previous one's 0.199 s"):
        servo.update(s[200], 0.199, u[200])
    with pytest.raises(ValueError, match="period"):
        servo.update(u[200], -1e-3)
    np.testing.assert_array_equal(servo.command, before[0])
    assert servo.periods == before[1]
    servo.update(s[200], 0.2, u[200])
    assert servo.periods == before[1] + 1 and servo.status == ServoStatus.OK


def test_a_loop_on_an_epoch_clock_runs_as_the_loop_on_the_servos_clock():
    """update_at(now, ...) with time.time()-like times (1.7e9 s) gives the run that update() with
    periods gives from 0: the servo keeps times relative to its origin, and a period within the
    clock's resolution of dt is dt (exact: the same operations on the same numbers)."""
    sc, s, u = _open_loop(300)
    s_star, chi_star = sc.project(sc.cdMo)
    own = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    epoch = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    start = 1.7e9
    with pytest.raises(ValueError, match="not finite"):
        epoch.update_at(start, np.full(8, np.nan), start, u[0])  # refused: the next now is the origin
    for k in range(300):
        now = start + (k + 1) * sc.dt
        own.update(s[k], k * sc.dt, u[k])
        epoch.update_at(now, s[k], now, u[k])
        np.testing.assert_array_equal(epoch.chi_hat, own.chi_hat)
        assert epoch.nu == own.nu
    assert epoch.origin == start + sc.dt and epoch.time == start + 300 * sc.dt
    with pytest.raises(ValueError, match="own clock"):
        own.update_at(1.0, u[0])
    with pytest.raises(ValueError, match="caller's clock"):
        epoch.update(u[0])


def test_status_nu_and_divergence_without_an_exception():
    sc, s, u = _open_loop(2000)
    s_star, chi_star = sc.project(sc.cdMo)
    waiting = ActiveServo(s_star, chi_star, ControlLaw.CLASSICAL, DepthSource.OBSERVER, sc)
    waiting.update(np.zeros(6))
    assert waiting.status == ServoStatus.BRAKING and np.isnan(waiting.nu)
    tight = ServoSettings()
    tight.max_inverse_depth = 1.2  # chi must pass 1.5 at the target's distance
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, tight)
    for k in range(1999):
        servo.update(s[k], k * sc.dt, u[k])
        if servo.status == ServoStatus.DIVERGED:
            break
    assert servo.status == ServoStatus.DIVERGED and servo_status_name(servo.status) == "diverged"
    assert "limits.max_inverse_depth" in servo.message
    np.testing.assert_allclose(servo.acceleration, -tight.brake_rate * u[k])


def test_motion_limits_from_a_robot_bound_the_command():
    """A free camera limited to 0.05 m/s per axis: its motion_limits() handed to the servo keep
    every command within them."""
    sc = Scenario()
    camera = FreeCamera(sc.cMo, 0.05, 0.0)
    limits = camera.motion_limits()
    assert isinstance(limits, MotionLimits) and limits.rates.shape == (3, 6)
    assert FreeCamera(sc.cMo).motion_limits() is None
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    for k in range(500):
        servo.set_motion_limits(camera.motion_limits())
        servo.update(sc.project(camera.cMo)[0], k * sc.dt, camera.velocity)
        assert np.all(np.abs(servo.command[:3]) <= 0.05 * (1 + 1e-12))
        camera.move(sc.dt)
        camera.set_velocity(servo.command)
    bad = MotionLimits()
    bad.rates = np.eye(6)[:2]
    with pytest.raises(ValueError, match="rates"):
        servo.set_motion_limits(bad)


def _image_margin(excitation: str) -> float:
    """Case 1 on a 240 x 240 camera (u0 = v0 = 120) from a pose whose tag starts 41 pixels inside the
    image: the features' closest approach to the image's border over the run (pixels, < 0 outside)."""
    config = load_config({"camera.width": 240, "camera.height": 240, "camera.u0": 120.0, "camera.v0": 120.0,
                          "active.fov_margin": 10.0, "active.excitation": excitation},
                         initial_pose=[0.0, 0.0, 0.65, 5.0, -5.0, 20.0])
    sc, cam = config.scenario, config.scenario.camera
    r = PaperExperiment(sc).run(cases=[1], progress=False).results[1]
    u, v = r.s_true[:, 0::2] * cam.px + cam.u0, r.s_true[:, 1::2] * cam.py + cam.v0
    return float(min(u.min(), cam.width - u.max(), v.min(), cam.height - v.max()))


def test_the_bounded_excitation_keeps_the_features_in_the_cameras_image():
    """[camera] and active.fov_margin reach the servo: its excitation keeps every feature inside the
    image (measured: 8.3 pixels from the border at the closest, the 10-pixel margin approached at
    active.limit_rate with the depth still being estimated), where the gradient excitation, which
    knows no image, takes them 166 pixels out."""
    assert _image_margin("bounded") > 0
    assert _image_margin("gradient") < 0
