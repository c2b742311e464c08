"""NormTask (eq. 4): projector, main task, singularity; SecondOrderIbvs (eq. 3)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visp_active import InteractionMatrix, NormTask, SecondOrderIbvs, SfmModel

from conftest import random_scene


def _task(seed):
    rng = np.random.default_rng(seed)
    s, chi, u = random_scene(rng)
    e = rng.uniform(-0.1, 0.1, 8)
    L = InteractionMatrix.compute(s, chi)
    Ld = InteractionMatrix.derivative(s, chi, L @ u, SfmModel.fu(s, chi, u))
    task = NormTask(4, 4)
    task.update(e, L, Ld, u)
    return task, e, L, Ld, u


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_projector_is_rank_five_and_annihilates_J(seed):
    task, *_ = _task(seed)
    P = task.projector
    J = task.jacobian
    np.testing.assert_allclose(J @ P, 0, atol=1e-12 * np.linalg.norm(J))  # rounding of a 6x6 product
    assert np.linalg.matrix_rank(P, tol=1e-9) == 5
    np.testing.assert_allclose(P @ P, P, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_main_task_holds_for_any_secondary_term(seed):
    task, e, L, Ld, u = _task(seed)
    r = np.random.default_rng(seed + 1).normal(0, 10, 6)
    nu_ddot = task.jacobian @ task.acceleration(r) + task.jacobian_derivative @ u
    assert nu_ddot == pytest.approx(-4 * task.nu_dot - 4 * task.nu, abs=1e-9 * (1 + np.linalg.norm(r)))
    assert task.nu == pytest.approx(np.linalg.norm(e), rel=1e-15)


def test_classical_law_solves_least_squares():
    _, e, L, Ld, u = _task(5)
    u_dot = SecondOrderIbvs(4, 4).acceleration(e, L, Ld, u)
    np.testing.assert_allclose(L.T @ (L @ u_dot + Ld @ u + 4 * L @ u + 4 * e), 0, atol=1e-9)


def test_singular_at_zero_error():
    _, _, L, Ld, u = _task(1)
    with pytest.raises(ValueError, match="singular"):
        NormTask(4, 4).update(np.zeros(8), L, Ld, u)
    with pytest.raises(ValueError, match="expected 8x6"):
        NormTask(4, 4).update(np.ones(8), L[:6], Ld, u)
    with pytest.raises(ValueError, match="kp"):
        NormTask(-4, 4)
