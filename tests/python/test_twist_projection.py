"""TwistProjection and OrbitExcitation from Python: the bounded excitation's two pieces, checked
against their optimality conditions (the C++ tests check them against brute force)."""
import numpy as np
import pytest

from visp_active import InteractionMatrix, OrbitExcitation, Scenario, TwistProjection

# The solver's answers come from 6 x 6 solves of entries of order 1: 1e-9 is far above their
# rounding and far below any difference a wrong working set makes (of order the bounds, 0.1).
TOL = 1e-9


def random_problem(rng, bounds, main_rows):
    """A desired twist outside a box of random bounds that 0 keeps, with a main task 0 satisfies."""
    C = rng.normal(size=(bounds, 6))
    c = rng.uniform(0.05, 0.3, size=bounds)
    M = rng.normal(size=(main_rows, 6))
    desired = rng.normal(size=6)
    desired -= np.linalg.pinv(M) @ (M @ desired) if main_rows else 0  # M desired = 0 = M feasible
    return C, c, M, desired


def kkt_residual(C, c, M, W, desired, x):
    """Stationarity with the binding bounds' multipliers: W (x - d) + M^T l + C_A^T mu = 0, mu >= 0."""
    binding = np.abs(C @ x - c) <= 1e-7
    A = np.vstack([M, C[binding]])
    multipliers, *_ = np.linalg.lstsq(A.T, -W @ (x - desired), rcond=None)
    residual = np.linalg.norm(A.T @ multipliers + W @ (x - desired))
    return residual, multipliers[len(M):]


@pytest.mark.parametrize("seed", range(20))
def test_the_projection_meets_the_optimality_conditions(seed):
    rng = np.random.default_rng(seed)
    C, c, M, desired = random_problem(rng, bounds=int(rng.integers(4, 24)), main_rows=int(rng.integers(0, 3)))
    w = rng.uniform(0.5, 100, size=6)
    p = TwistProjection()
    p.set_weights(w)
    for row, limit in zip(C, c):
        p.add_bound(row, limit)
    outcome, x = p.project(M, desired, np.zeros(6))
    assert outcome == TwistProjection.Outcome.SOLVED
    assert p.satisfied(x) and np.all(C @ x <= c + TOL * np.maximum(1, np.abs(c)))
    np.testing.assert_allclose(M @ x, M @ desired, atol=TOL)
    residual, mu = kkt_residual(C, c, M, np.diag(w), desired, x)
    assert residual <= 1e-7 * (1 + np.linalg.norm(desired)) and np.all(mu >= -1e-7), (residual, mu)


def test_one_bound_is_the_closed_form_weighted_projection():
    w = np.array([100, 100, 1, 1, 1, 1.0])
    a, c = np.array([1.0, 0.5, 0, 0, 0.2, 0]), 0.1
    desired = np.array([0.7, 0.1, 0.2, 0, 0, 0.3])
    p = TwistProjection()
    p.set_weights(w)
    p.add_bound(a, c)
    outcome, x = p.project(np.zeros((0, 6)), desired, np.zeros(6))
    expected = desired - (a @ desired - c) / (a @ (a / w)) * (a / w)
    assert outcome == TwistProjection.Outcome.SOLVED
    np.testing.assert_allclose(x, expected, atol=TOL)


def test_a_desired_twist_within_the_bounds_is_the_answer_and_a_bad_start_fails():
    p = TwistProjection()
    p.add_bound(np.eye(6)[0], 0.1)
    outcome, x = p.project(np.zeros((0, 6)), np.full(6, 0.05), np.zeros(6))
    assert outcome == TwistProjection.Outcome.INSIDE and np.array_equal(x, np.full(6, 0.05))
    outcome, x = p.project(np.zeros((0, 6)), np.full(6, 0.5), np.full(6, 0.5))
    assert outcome == TwistProjection.Outcome.FAILED and x is None
    with pytest.raises(ValueError, match="not finite"):
        p.add_bound(np.array([np.nan, 0, 0, 0, 0, 0]), 1)
    with pytest.raises(ValueError, match="positive"):
        p.set_weights(np.array([1, 1, 0, 1, 1, 1.0]))


def view(pose_deg=(0.03, -0.02, 0.65, 10, -15, 30)):
    sc = Scenario()
    s, chi = sc.project(Scenario.pose_from_degrees(*pose_deg))
    return InteractionMatrix.compute(s, chi)


def test_the_orbit_lies_in_the_main_tasks_null_space_and_moves_laterally():
    L = view()
    M = np.array([[0.3, -0.2, 0.1, 0.5, 0.4, -0.6]])
    M /= np.linalg.norm(M)
    orbit = OrbitExcitation(1.0)
    orbit.update(L, M, TwistProjection(), np.zeros(6), 0.5, 1e-3)
    q = orbit.twist
    # the lateral velocity holds to about |L|^2 / LATERAL_WEIGHT (1e-3: L's squares are of order 10)
    assert abs(M @ q)[0] <= 1e-12
    np.testing.assert_allclose(q[:2], [np.cos(orbit.angle), np.sin(orbit.angle)], atol=1e-3)
    assert orbit.reachable_speed == pytest.approx(0.5), "no bound: the speed asked"


def test_the_orbit_turns_towards_the_free_direction_at_most_its_rate():
    L, none = view(), np.zeros((0, 6))
    orbit = OrbitExcitation(2.0)
    orbit.update(L, none, TwistProjection(), np.zeros(6), 0.5, 1e-3)
    start = orbit.angle
    blocked = TwistProjection()  # the lateral speed along the current direction bounded to 0.01 m/s
    blocked.add_bound(np.r_[np.cos(start), np.sin(start), 0, 0, 0, 0], 0.01)
    blocked.add_bound(-np.r_[np.cos(start), np.sin(start), 0, 0, 0, 0], 0.01)
    h = 1e-3
    for _ in range(5):
        before = orbit.angle
        orbit.update(L, none, blocked, np.zeros(6), 0.5, h)
        assert abs(np.angle(np.exp(1j * (orbit.angle - before)))) <= 2.0 * h + 1e-12
    assert orbit.angle != start
    with pytest.raises(ValueError):
        orbit.update(L, none, blocked, np.zeros(6), -0.5, h)
