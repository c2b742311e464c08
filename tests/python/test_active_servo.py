"""ActiveServo from Python: the bindings mirror the C++ class, and a Python loop reproduces the C++ one."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from visp_active import (ActiveServo, Case, CaseSimulation, ControlLaw, DepthSource, FreeCamera, Phase, Scenario,
                         ServoSettings, case_depth_source, case_law)

EXAMPLES = os.environ.get("VISP_ACTIVE_EXAMPLES")


def python_loop(scenario: Scenario, case: Case):
    """sensor (exact projection) -> ActiveServo -> FreeCamera, written in Python: rows of t, cMo
    (metres, theta-u radians), u, nu, |z| as the example's CSV, and chi_hat."""
    s_star, chi_star = scenario.project(scenario.cdMo)
    servo = ActiveServo(s_star, chi_star, case_law(case), case_depth_source(case), scenario)
    camera = FreeCamera(scenario.cMo)
    rows, chi_hat = [], []
    for k in range(round(scenario.duration / scenario.dt) + 1):
        cMo = camera.cMo()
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
