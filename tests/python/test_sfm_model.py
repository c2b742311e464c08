"""SfmModel (eq. 1) through the bindings: against the paper's formulas written out in numpy."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visp_active import InteractionMatrix, SfmModel

from conftest import random_scene

seeds = st.integers(min_value=0, max_value=2**32 - 1)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_model_velocity_is_L_times_twist(seed):
    # eq. (1) and s' = L u are the same kinematics; products of O(1) doubles: 1e-12.
    s, chi, u = random_scene(np.random.default_rng(seed))
    np.testing.assert_allclose(SfmModel.s_dot(s, chi, u), InteractionMatrix.compute(s, chi) @ u, atol=1e-12)
    np.testing.assert_allclose(SfmModel.s_dot(s, chi, u), SfmModel.fm(s, u) + SfmModel.omega(s, u).T @ chi,
                               atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_paper_formulas(seed):
    s, chi, u = random_scene(np.random.default_rng(seed))
    x, y = s[0::2], s[1::2]
    v, w = u[:3], u[3:]
    omega = np.column_stack([x * v[2] - v[0], y * v[2] - v[1]])
    np.testing.assert_allclose(SfmModel.sigma_squared(s, u), (omega**2).sum(axis=1), atol=1e-14)
    np.testing.assert_allclose(SfmModel.fu(s, chi, u), v[2] * chi**2 + (y * w[0] - x * w[1]) * chi, atol=1e-14)
    fm = np.column_stack([x * y * w[0] - (1 + x**2) * w[1] + y * w[2], (1 + y**2) * w[0] - x * y * w[1] - x * w[2]])
    np.testing.assert_allclose(SfmModel.fm(s, u), fm.ravel(), atol=1e-14)


def test_gradient_matches_finite_differences():
    s, _, u = random_scene(np.random.default_rng(3))
    h = 1e-6
    fd = [(SfmModel.mean_sigma_squared(s, u + h * e) - SfmModel.mean_sigma_squared(s, u - h * e)) / (2 * h)
          for e in np.eye(6)]
    # sigma^2 is quadratic in u: central differences are exact but for rounding, eps / h ~ 1e-10.
    np.testing.assert_allclose(SfmModel.mean_sigma_squared_gradient(s, u), fd, atol=1e-8)


def test_bad_shapes_raise_value_errors():
    with pytest.raises(ValueError, match="2N|entries"):
        SfmModel.fm(np.zeros(3), np.zeros(6))
    with pytest.raises(ValueError, match="6 entries"):
        SfmModel.fm(np.zeros(8), np.zeros(5))
    with pytest.raises(ValueError, match="1-D"):
        SfmModel.fm(np.zeros((4, 2)), np.zeros(6))
    with pytest.raises(TypeError):
        SfmModel.fm("not an array", np.zeros(6))
