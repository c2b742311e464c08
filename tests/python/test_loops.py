"""The controller in the loops users run (issue 15): a late camera, a period that jitters, a camera at
10 Hz. The populations are measured by benchmarks/tables/loops.py (figures in docs); these are the
checks that fail when a mechanism is taken away."""
import collections
import json
from pathlib import Path

import numpy as np
import pytest

from visp_active import (ActiveServo, Case, CaseSimulation, ControlLaw, DepthSource, FreeCamera, GeometricSensor,
                         PaperExperiment, Scenario, ServoStatus, load_config)
from visp_active.sweep import claim_poses

POSES = claim_poses()
PAPER_TOML = Path(__file__).resolve().parents[2] / "data" / "paper.toml"


def _late_camera_loop(pose, honest: bool, latency=0.033, rate=60.0, duration=5.0):
    """Case 1 in a Python loop: exact features exposed at 60 Hz, given to the servo `latency` later,
    stamped with their exposure time (honest) or with their arrival (the stamp ignored). Returns
    the final nu / nu0 (NaN when a point went behind the camera), the final depth error
    |chi - chi_hat| / |chi| and the servo's status."""
    sc = load_config(initial_pose=pose).scenario
    s_star, chi_star = sc.project(sc.cdMo)
    servo = ActiveServo(s_star, chi_star, ControlLaw.ACTIVE, DepthSource.OBSERVER, sc)
    servo.set_measurement_period(1 / rate)
    camera, pending = FreeCamera(sc.cMo), collections.deque()
    nu0 = None
    for k in range(round(duration / sc.dt) + 1):
        t = k * sc.dt
        try:
            s, chi = sc.project(camera.cMo)
        except ValueError:  # behind the camera: the run left physics
            return float("nan"), float("nan"), servo.status
        nu0 = nu0 or float(np.linalg.norm(s - s_star))
        if k == 0 or np.floor(t * rate + 1e-9) > np.floor((t - sc.dt) * rate + 1e-9):
            pending.append((t, s))
        if pending and pending[0][0] + latency <= t + 1e-9:
            exposed, features = pending.popleft()
            servo.update(features, exposed if honest else t, camera.velocity)
        else:
            servo.update(camera.velocity)
        camera.move(sc.dt)
        camera.set_velocity(servo.command)
    z = float(np.linalg.norm(chi - servo.chi_hat) / np.linalg.norm(chi))
    return float(np.linalg.norm(s - s_star)) / nu0, z, servo.status


@pytest.mark.parametrize("index", [0, 2, 5])
def test_a_late_frame_is_used_at_its_stamp_and_ignoring_the_stamp_does_worse(index):
    """33 ms late at 60 Hz: used at its exposure time the servo converges and so does the estimate;
    taken as current (the stamp ignored) the innovation is compared with the wrong prediction and
    the estimate ends biased: measured 20 to 130 times the honest final depth error at the first 8
    claim poses (with the gradient excitation, case 1 diverged at each of them)."""
    honest, z_honest, status = _late_camera_loop(POSES[index], honest=True)
    assert status == ServoStatus.OK and honest < 1e-2, honest  # 1 % of nu0 within the 5 s run (case 4: 3.3 s)
    ignored, z_ignored, status = _late_camera_loop(POSES[index], honest=False)
    assert status == ServoStatus.DIVERGED or not ignored < 1e-2 or z_ignored > 10 * z_honest, (z_ignored, z_honest)


@pytest.fixture(scope="module")
def jittered():
    out = {}
    for i, pose in enumerate(POSES):
        sc = load_config({"simulation.period_jitter": 0.2}, initial_pose=pose).scenario
        out[i] = CaseSimulation(sc, Case.ACTIVE).run().metrics
    return out


@pytest.mark.parametrize("index", range(len(POSES)), ids=lambda i: f"pose{i}")
def test_case_1_converges_with_a_period_that_jitters_by_20_percent(jittered, index):
    m = jittered[index]
    assert m.converged and m.nu_final <= 1e-4 * m.nu0, (POSES[index], m.nu_final / m.nu0)


@pytest.mark.parametrize("index", [0, 4, 7, 22])
def test_at_10_hz_every_case_ends_with_a_named_status(index):
    """A 10 Hz camera used to make the observer's Euler correction diverge and throw out of
    ActiveServo.update; the discrete correction holds, and whatever happens is a status."""
    exp = PaperExperiment.from_config(initial_pose=POSES[index], mode="image", camera_rate=10.0)
    exp.run(cases=(1, 3, 4), progress=False)
    for case, r in exp.results.items():
        assert r.status in {"completed", "target_lost", "diverged", "point_behind_camera"}, (case, r.status)
        assert r.status == "completed", (case, r.message)


def test_a_geometric_run_can_be_late_too():
    """camera.latency applies to geometric mode's exact features: the frames reach the servo 33 ms
    after their exposure, stamped with it."""
    config = load_config({"camera.latency": 0.033})
    exp = PaperExperiment(config.scenario, image=config.image).run(cases=[1], progress=False)
    r = exp.results[1]
    first = int(np.argmax(r.frame))
    assert r.t[first] == pytest.approx(0.033)
    assert r.status == "completed" and r.figures.nu_final <= 1e-4 * r.figures.nu0


def test_a_geometric_run_at_a_camera_rate_is_the_rate_s_run_never_the_every_period_one(tmp_path, capsys):
    """camera.geometric_rate (or --camera-rate in geometric mode) gives GeometricSensor(scenario,
    rate)'s run: exact features at 30 Hz; 0, the default, a measurement every period (Fig. 1)."""
    from visp_active.cli import main

    sc = load_config().scenario
    at30 = CaseSimulation(sc, Case(1), GeometricSensor(sc, 30.0)).run()
    every = CaseSimulation(sc, Case(1)).run()
    config = load_config({"camera": {"geometric_rate": 30.0}})
    keyed = CaseSimulation(config.scenario, Case(1)).run()
    np.testing.assert_array_equal(keyed.nu, at30.nu)
    assert not np.array_equal(every.nu, at30.nu), "the rate changes the run"
    assert keyed.frame.sum() == pytest.approx(30 * sc.duration, abs=1), "30 frames a second"
    assert main(["paper", "--out", str(tmp_path / "a"), "--camera-rate", "30"]) == 0
    doc = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert doc["mode"] == "geometric" and doc["camera_rate"] == 30.0
    assert doc["cases"]["1"]["nu_final"] == pytest.approx(float(at30.nu[-1]), rel=1e-12, abs=0)
    capsys.readouterr()
    # a file of every key: those geometric mode does not read are listed once, the run goes on
    assert main(["paper", "--out", str(tmp_path / "b"), "--config", str(PAPER_TOML)]) == 0
    out = capsys.readouterr().out
    assert out.count("geometric mode does not read camera.rate, ") == 1, out
    assert "detector.decimation" in out and "camera.geometric_rate" not in out.split("does not read")[1].split("\n")[0]


def test_a_study_sweeps_the_geometric_rate(tmp_path):
    """camera.geometric_rate is a key as any other: a grid over it runs each rate's loop (the 30 Hz
    run's metrics are GeometricSensor(scenario, 30)'s, the 0 one's every period's)."""
    from visp_active import Study

    spec = {"study": {"scenarios": 1, "seed": 3, "cases": [1]}, "base": {"simulation.duration": 2.0},
            "vary": {"camera.geometric_rate": {"grid": [0.0, 30.0]}}}
    records = Study.from_spec(spec).run(out=tmp_path / "s", workers=1).results
    by_rate = {row["camera.geometric_rate"]: row for _, row in records.iterrows()}
    sc = load_config({"simulation": {"duration": 2.0}}).scenario
    for rate in (0.0, 30.0):
        log = CaseSimulation(sc, Case(1), GeometricSensor(sc, rate)).run()
        assert by_rate[rate]["nu_final"] == pytest.approx(float(log.nu[-1]), rel=1e-12, abs=0), rate


def test_on_the_viper_the_criterion_sees_the_error_the_observer_has():
    """The excitation criterion's indicator is the observer's predicted error: it follows the
    actual fraction of the depth error left, max_i |z_i| / |z_i(0)|, also where the arm's joint
    speed limits make the excitation's direction turn. At this pose the accumulated rate
    Phi = integral of sqrt(alpha) sigma_i, the criterion before, predicts 1 % left at 2.22 s while
    12.7 % is: the indicator then says 12.3 %. Tolerance: the linearisation (f_u's curvature and
    chi's own motion over a 40 % initial error), measured 0.017 at most while the norm law runs."""
    # the gradient excitation, whose direction the joint speed limits turn (the bounded one holds it),
    # with the target straight in front of the base, where the figures above were measured (the
    # default placement moved it 15 cm aside, and this pose's joint speeds bind less there)
    tilt = np.radians(34)
    fMo = np.eye(4)
    fMo[:3, :3] = [[0, -np.cos(tilt), np.sin(tilt)], [-1, 0, 0], [0, -np.sin(tilt), -np.cos(tilt)]]
    fMo[:3, 3] = [0.80, 0.0, 0.06]
    config = load_config({"robot.kind": "viper850", "active.excitation": "gradient",
                          "robot.target": [float(x) for x in Scenario.pose_to_degrees(fMo)]},
                         initial_pose=[-0.0251, 0.04, 0.7199, -7.3298, -1.944, 8.7201])
    r = PaperExperiment(config.scenario).run(cases=[1], progress=False).results[1]
    actual = (np.abs(r.chi - r.chi_hat) / np.abs(r.chi - r.chi_hat)[0]).max(axis=1)
    norm = r.phase == 0
    norm[np.argmax(~norm):] = False  # up to the first switch
    assert np.abs(r.indicator - actual)[norm].max() <= 0.03
    omega = np.stack([r.s[:, 0::2] * r.u[:, [2]] - r.u[:, [0]], r.s[:, 1::2] * r.u[:, [2]] - r.u[:, [1]]], axis=2)
    phi = np.cumsum(np.sqrt(config.scenario.alpha) * np.linalg.norm(omega, axis=2) * config.scenario.dt, axis=0)
    k = int(np.argmax(((1 + phi) * np.exp(-phi)).max(axis=1) < 0.01))  # the old criterion's "1 % left"
    assert k > 0 and actual[k] > 0.1 and abs(r.indicator[k] - actual[k]) <= 0.03, (r.t[k], actual[k], r.indicator[k])
