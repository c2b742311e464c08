"""Property tests of every public entry point of the bindings with arbitrary input (issue 10).

Whatever a Python caller passes, a call returns or raises a Python exception; it never kills the
interpreter. Run in a subprocess by tests/python/test_fuzz.py, so that a crash is a failure and not
a dead test runner. 2000 examples per entry point (FUZZ_EXAMPLES to change).
"""
import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import visp_active as va

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "2000"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck))
# clean refusals: a Python exception of these kinds; anything else, or a crash, is a bug
REFUSALS = (ValueError, TypeError, RuntimeError, IndexError, OverflowError, ArithmeticError)

floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.sampled_from([0.0, -0.0, 1e-300, 1e150, -1e150, 1e308, 0.5, -1.0, 2.0]))


def arrays(max_side=10, ndim=(1, 2)):
    return hnp.arrays(np.float64, hnp.array_shapes(min_dims=min(ndim), max_dims=max(ndim), min_side=0, max_side=max_side),
                      elements=floats)


def good(n):
    """Plausible values: a feature vector of n points, or a twist."""
    return hnp.arrays(np.float64, n, elements=st.floats(-1, 1))


# what a caller may pass instead of numbers: none may be coerced (strict bindings, issue 16)
not_numbers = st.one_of(
    hnp.arrays(hnp.unicode_string_dtypes(max_len=3), st.integers(0, 8)),
    hnp.arrays(np.complex128, st.integers(0, 8)),
    hnp.arrays(hnp.datetime64_dtypes(), st.integers(0, 8)),
    hnp.arrays(np.bool_, st.integers(0, 8)),
    st.builds(lambda n: np.array([1.0] * n, dtype=object), st.integers(0, 8)),
    st.builds(lambda n: np.ma.masked_array(np.ones(n), mask=[True] * n), st.integers(1, 8)),
    st.binary(max_size=8), st.lists(st.text(max_size=2), min_size=1, max_size=8))
anything = st.one_of(arrays(), arrays(4, (1,)), st.none(), st.integers(-10, 10), st.text(max_size=3),
                     st.lists(floats, max_size=8), good(8), good(6), not_numbers)


@FUZZ
@given(not_numbers)
def test_nothing_but_real_numbers_is_taken_for_an_array(value):
    """Strings, complex numbers, datetimes, booleans, objects and masked arrays are refused with
    TypeError, never coerced."""
    for f in (lambda v: va.Observer(500, 1).initialize(v, np.ones(4)), lambda v: va.SfmModel.sigma_squared(v, np.zeros(6)),
              lambda v: va.InteractionMatrix.compute(v, np.ones(4))):
        with pytest.raises(TypeError):
            f(value)


def call(f, *args):
    try:
        f(*args)
    except REFUSALS:
        pass


@FUZZ
@given(st.sampled_from(["fm", "omega", "sigma_squared", "mean_sigma_squared", "mean_sigma_squared_gradient"]),
       anything, anything)
def test_sfm_model_two_arguments(name, a, b):
    call(getattr(va.SfmModel, name), a, b)


@FUZZ
@given(st.sampled_from(["fu", "s_dot"]), anything, anything, anything)
def test_sfm_model_three_arguments(name, a, b, c):
    call(getattr(va.SfmModel, name), a, b, c)


@FUZZ
@given(anything, anything, anything, anything)
def test_interaction_matrix(s, chi, s_dot, chi_dot):
    call(va.InteractionMatrix.compute, s, chi)
    call(va.InteractionMatrix.derivative, s, chi, s_dot, chi_dot)


@FUZZ
@given(floats, floats, anything, anything, anything, floats, floats)
def test_observer(alpha, d, s0, chi0, u, weight, dt):
    try:
        obs = va.Observer(alpha, d)
    except REFUSALS:
        obs = va.Observer(500, 1)
    call(obs.initialize, s0, chi0)
    call(obs.compute_derivatives, s0, u)
    call(obs.correct, s0, u, weight)
    call(obs.predict, u)
    call(obs.integrate, dt)
    call(obs.gain, 3)


@FUZZ
@given(floats, floats, anything, anything, anything, anything)
def test_second_order_ibvs(kp, kv, e, L, Ld, u):
    try:
        law = va.SecondOrderIbvs(kp, kv)
    except REFUSALS:
        law = va.SecondOrderIbvs(4, 4)
    call(law.acceleration, e, L, Ld, u)
    call(law.acceleration, e, L, Ld, u, u, 2)


@FUZZ
@given(anything, anything, anything, anything, anything, floats)
def test_norm_and_alignment_tasks(e, L, Ld, u, r, k_align):
    task = va.NormTask(4, 4)
    call(task.update, e, L, Ld, u)
    call(task.acceleration, r)
    call(task.project, r)
    call(task.projector)
    call(va.AlignmentTask.perpendicular_error, e, r)
    try:
        align = va.AlignmentTask(k_align)
    except REFUSALS:
        align = va.AlignmentTask(10)
    call(align.acceleration, task, e, L, Ld, u)


@FUZZ
@given(st.tuples(floats, floats, floats, floats, floats), anything, anything, anything)
def test_active_cost(gains, s, u, P):
    try:
        cost = va.ActiveCost(*gains)
    except REFUSALS:
        cost = va.ActiveCost(1, 10, 1, 4)
    for name in ("value", "gradient"):
        call(getattr(cost, name), s, u)
    call(cost.term, s, u, True)
    call(cost.ascent_ratio, s, u, P)
    call(cost.seed_direction, s, u, P)
    call(cost.add_swirl_penalty, s, u, P, u)


@FUZZ
@given(floats, floats, floats, anything, anything, anything, anything)
def test_activation_criterion(on, off, alpha, predicted, xi, chi_hat, chi):
    for mode in va.ActivationCriterion.Mode.__members__.values():
        try:
            crit = va.ActivationCriterion(mode, on, off, alpha)
        except REFUSALS:
            crit = va.ActivationCriterion(mode, 0.1, 0.01, 500)
        call(crit.update, predicted, xi, chi_hat, chi)


@FUZZ
@given(floats, floats, floats, st.booleans(), anything, anything, anything, floats)
def test_switching_phases(nu_s, rho, nu_f, active, e, e_dot, L, t):
    try:
        sw = va.SwitchingPhases(nu_s, rho, nu_f, True)
    except REFUSALS:
        sw = va.SwitchingPhases(0.05, 0.05, 0.01, True)
    call(sw.update, t, e, e_dot, L, active)
    call(va.SwitchingPhases.unreachable_fraction, e, L)


@FUZZ
@given(anything, anything, anything, anything, floats, st.sampled_from(list(va.ControlLaw.__members__.values())),
       st.sampled_from(list(va.DepthSource.__members__.values())))
def test_active_servo(s_star, chi_star, s, u, stamp, law, depth):
    try:
        servo = va.ActiveServo(s_star, chi_star, law, depth)
    except REFUSALS:
        sc = va.Scenario()
        servo = va.ActiveServo(*sc.project(sc.cdMo), law, va.DepthSource.OBSERVER)
    call(servo.set_true_depths, chi_star)
    call(servo.set_measurement_period, stamp)
    for _ in range(3):
        call(servo.update, s, stamp, u)
        call(servo.update, u)


@FUZZ
@given(anything, floats, floats, anything, floats)
def test_robots(pose, a, b, v, dt):
    for make in (lambda: va.FreeCamera(pose, a, b), lambda: va.Viper850Robot(v, pose, a, a, b),
                 lambda: va.Afma6Robot(v, pose, a, b, a, b)):
        try:
            robot = make()
        except REFUSALS:
            continue
        call(robot.set_velocity, v)
        call(robot.move, dt)
        call(robot.cMo)
        call(robot.motion_limits)
    for arm in (va.Viper850Robot, va.Afma6Robot):
        call(arm.solve_joints, pose, pose, v)
        call(arm.camera_pose_at, v)


@FUZZ
@given(anything, floats, anything, anything, anything, anything, floats, floats)
def test_twist_projection_and_orbit(row, limit, main, desired, feasible, L, speed, h):
    projection = va.TwistProjection()
    call(projection.add_bound, row, limit)
    call(projection.set_weights, desired)
    call(projection.satisfied, desired)
    call(projection.largest_step, desired, feasible, limit)
    call(projection.project, main, desired, feasible)
    for turn_rate in (speed, 1.0):
        try:
            orbit = va.OrbitExcitation(turn_rate)
        except REFUSALS:
            continue
        call(orbit.update, L, main, projection, feasible, speed, h)


@FUZZ
@given(st.dictionaries(st.sampled_from(sorted(va.config.KEYS)), st.one_of(floats, st.integers(-2**70, 2**70),
                                                                          st.text(max_size=4), st.booleans(),
                                                                          st.lists(floats, max_size=7)),
                       max_size=4))
def test_load_config_with_any_values(table):
    call(va.load_config, table)


@FUZZ
@given(anything, anything)
def test_scenario(pose, points):
    sc = va.Scenario()
    for name, value in (("cMo", pose), ("cdMo", pose), ("points", points), ("displacement", points)):
        try:
            setattr(sc, name, value)
        except REFUSALS:
            pass
    call(sc.validate)
    call(sc.project, pose)
    call(va.Scenario.pose_to_degrees, pose)


@FUZZ
@given(hnp.arrays(np.uint8, hnp.array_shapes(min_dims=2, max_dims=2, min_side=0, max_side=48)))
def test_tag_detector_on_any_image(image):
    cam = va.CameraSettings()
    detector = va.TagDetector(cam.px, cam.py, cam.u0, cam.v0)
    call(detector.detect, image)


@FUZZ
@given(anything)
def test_tag_scene_from_any_pose(pose):
    scene = va.TagScene(va.config.default_texture(), 0.10, va.CameraSettings())
    call(scene.render, pose)


SCENARIO_FIELDS = {
    "kp": (0.1, 40), "kv": (0.1, 40), "alpha": (1, 5e4), "d": (0.1, 10), "chi_hat0": (0.05, 20), "k": (0.1, 10),
    "gamma": (0.1, 10), "k_sigma": (0.1, 50), "k_d": (0.1, 20), "nu_switch": (0.005, 0.3), "k_align": (0.5, 50),
    "seed": (0, 1), "swirl_limit": (0, 100), "threshold_on": (0.001, 0.99), "threshold_off": (0.001, 0.5),
    "max_translation_speed": (0, 2), "max_rotation_speed": (0, 5), "limit_rate": (0.1, 10), "period_jitter": (0, 0.5),
    "max_latency": (0, 0.3),
}


@settings(max_examples=int(os.environ.get("FUZZ_SCENARIOS", "1000")), deadline=None, derandomize=True,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.fixed_dictionaries({k: st.floats(*v) for k, v in SCENARIO_FIELDS.items()}),
       hnp.arrays(np.float64, 6, elements=st.floats(-1, 1)), st.sampled_from([1, 2, 3, 4]),
       st.floats(0.5, 3.0), st.booleans())
def test_random_validated_scenarios_run_to_a_status(fields, pose, case, duration, aligned):
    """Random scenarios that pass validate() run to the end with a status, never a crash."""
    sc = va.Scenario()
    for k, v in fields.items():
        setattr(sc, k, v)
    sc.align_when_inactive = aligned
    sc.cMo = va.Scenario.pose_from_degrees(0.2 * pose[0], 0.2 * pose[1], 0.65 + 0.5 * pose[2], 60 * pose[3],
                                           60 * pose[4], 180 * pose[5])
    sc.duration, sc.record_every = duration, 0
    try:
        sc.validate()
    except ValueError:
        return
    log = va.CaseSimulation(sc, va.Case(case)).run()
    assert log.status in {"completed", "diverged", "point_behind_camera", "target_lost"}, log.status
    m = log.metrics
    assert log.status != "completed" or (math.isfinite(m.nu_final) and m.v_max <= sc.divergence_speed)


SEQUENCE_FIELDS = ("px", "py", "u0", "v0", "width", "height", "rate", "latency", "dt", "points", "desired_features",
                   "desired_depths", "folder", "frame_stamp", "frame_arrival", "frame_image", "frame_corners",
                   "period_stamp", "period", "twist", "pose_stamp", "pose")
paths = st.one_of(st.text(max_size=12), st.sampled_from(["", "/", "/dev/zero", "/dev/null", "/proc/self/mem",
                                                         "a\x00b", "..", "/tmp",
                                                         str(Path(__file__).parents[2] / "examples" / "replay-log")]))


def _valid_sequence():
    """Three control periods and two corner frames of the square target seen from 0.5 m."""
    seq = va.Sequence()
    seq.points = np.array([[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0]], dtype=float)
    seq.desired_features = np.array([-0.1, -0.1, 0.1, -0.1, 0.1, 0.1, -0.1, 0.1])
    seq.period_stamp, seq.period, seq.twist = np.array([0, 1e-3, 2e-3]), np.full(3, 1e-3), np.zeros((3, 6))
    seq.frame_stamp = seq.frame_arrival = np.array([0, 1e-3])
    seq.frame_corners = np.array([[280.0, 200, 360, 200, 360, 280, 280, 280]] * 2)
    return seq


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(SEQUENCE_FIELDS), anything), max_size=8), st.integers(-2, 10), paths)
def test_a_sequence_filled_with_anything_is_validated_saved_or_refused(tmp_path_factory, fields, k, path):
    """A Sequence filled from Python with anything (arrays of any shape, strings, lists of names):
    validate(), frame_features(), pose_at(), save() and a replay return or raise; load() of any
    path too (a device, a /proc file, a name with NUL)."""
    seq = _valid_sequence() if k >= 5 else va.Sequence()  # then only some of its fields changed
    for name, value in fields:
        call(setattr, seq, name, value)
    call(seq.validate)
    call(seq.frame_features, k)
    call(seq.pose_at, k)
    try:
        seq.save(str(tmp_path_factory.mktemp("saved") / "rec"))
    except (*REFUSALS, OSError):
        pass
    call(lambda: va.SequenceReplay(seq, va.ServoSettings()).run_steps(50))
    call(va.Sequence.load, path)
