"""Observer (eq. 2): closed-form response under constant excitation, gains, errors."""
import numpy as np
import pytest

from visp_active import Observer


def run_constant_excitation(dt: float, alpha: float = 500.0):
    """Lateral translation, no rotation: Omega_i = (-vx, -vy), sigma constant, f_u = 0, chi constant.

    The image motion is then exact in closed form: x' = -vx chi, y' = -vy chi.
    """
    v = np.array([0.1, -0.04, 0.0, 0.0, 0.0, 0.0])
    chi = np.array([1.6, 1.2, 2.0])
    s0 = np.array([0.1, 0.0, -0.2, 0.1, 0.05, -0.1])
    obs = Observer(alpha, 1.0)
    obs.initialize(s0, np.ones(3))
    sigma = np.hypot(v[0], v[1])
    w = np.sqrt(alpha) * sigma
    z0 = chi - 1.0
    T = 8 / w
    t = np.arange(0, T, dt)
    gap = 0.0
    for tk in t:
        s = s0 + tk * np.repeat(chi, 2) * -np.tile(v[:2], 3)
        z = chi - obs.chi_hat
        gap = max(gap, np.max(np.abs(z - z0 * (1 + w * tk) * np.exp(-w * tk)) / np.abs(z0)))
        obs.compute_derivatives(s, v)
        obs.integrate(dt)
    return gap


def test_z_follows_the_critically_damped_closed_form():
    # Explicit Euler: the gap is O(dt), so it must be small and halve with dt; a wrong gain or
    # innovation leaves a gap that does not shrink with dt.
    g1, g2 = run_constant_excitation(2e-4), run_constant_excitation(1e-4)
    assert g1 < 0.02
    assert g1 / g2 == pytest.approx(2.0, abs=0.2)


def test_exposes_sigma_xi_and_estimates():
    obs = Observer(500, 1)
    obs.initialize(np.zeros(8), np.full(4, 1.5))
    s = np.full(8, 0.01)
    obs.compute_derivatives(s, np.array([0.1, 0, 0, 0, 0, 0]))
    np.testing.assert_array_equal(obs.xi, s)
    np.testing.assert_allclose(obs.sigma_squared, np.full(4, 0.01), atol=1e-15)
    assert obs.chi_hat.shape == (4,) and obs.s_hat.shape == (8,)
    H = obs.gain(0)
    np.testing.assert_allclose(H, np.diag([2 * np.sqrt(500) * 0.1, 1.0]), atol=1e-12)


def test_a_frame_correction_has_the_continuous_poles_at_any_rate():
    """Frames every T corrected with Observer.correct: the error before the k-th correction is the
    double pole p = exp(-kappa)'s z0 p^k (1 + k (1 - p) / p), kappa = sqrt(alpha) sigma T, stable at
    any kappa (one Euler step per frame diverges past kappa = 0.83). Same scene as above; the
    features move linearly, so the gap is rounding (1e-9)."""
    v = np.array([0.1, -0.04, 0.0, 0.0, 0.0, 0.0])
    chi = np.array([1.6, 1.2, 2.0])
    s0 = np.array([0.1, 0.0, -0.2, 0.1, 0.05, -0.1])
    alpha, sigma, m = 500.0, np.hypot(0.1, 0.04), 25
    for kappa in (1.0, 1.5, 2.0):
        T = kappa / (np.sqrt(alpha) * sigma)
        obs = Observer(alpha, 1.0)
        obs.initialize(s0, np.ones(3))
        p = np.exp(-kappa)
        for k in range(10):
            t = k * T
            z = (chi - obs.chi_hat) / (chi - 1.0)
            np.testing.assert_allclose(z, p**k * (1 + k * (1 - p) / p), rtol=0, atol=1e-9)
            obs.correct(s0 + t * np.repeat(chi, 2) * -np.tile(v[:2], 3), v, T)
            obs.integrate(T / m)
            for _ in range(m - 1):
                obs.predict(v)
                obs.integrate(T / m)


def test_the_predicted_error_is_the_fraction_left():
    """Under a fixed excitation the error dynamics are linear: predicted_error equals |z / z0| (the
    features stepped with the observer's own Euler step so that nothing else differs)."""
    v = np.array([0.1, -0.04, 0.0, 0.0, 0.0, 0.0])
    chi = np.array([1.6, 1.2, 2.0])
    s = np.array([0.1, 0.0, -0.2, 0.1, 0.05, -0.1])
    obs, dt = Observer(500, 1.0), 1e-3
    obs.initialize(s, np.ones(3))
    for _ in range(3000):  # sqrt(alpha) sigma t = 7.2: (1 + 7.2) e^-7.2 = 0.6 % left
        np.testing.assert_allclose(obs.predicted_error, np.abs((chi - obs.chi_hat) / (chi - 1.0)), rtol=0, atol=1e-12)
        obs.compute_derivatives(s, v)
        s = s + dt * np.repeat(chi, 2) * -np.tile(v[:2], 3)
        obs.integrate(dt)
    assert np.all(obs.predicted_error < 0.05)
    obs.reset_predicted_error()
    np.testing.assert_array_equal(obs.predicted_error, 1.0)


def test_bad_use_raises_instead_of_crashing():
    with pytest.raises(ValueError, match="alpha"):
        Observer(-1, 1)
    obs = Observer(500, 1)
    with pytest.raises(RuntimeError, match="initialize"):
        obs.compute_derivatives(np.zeros(8), np.zeros(6))
    with pytest.raises(ValueError, match="positive"):
        obs.initialize(np.zeros(8), np.array([1.0, -1.0, 1.0, 1.0]))
    with pytest.raises(RuntimeError, match="initialize"):
        obs.predict(np.zeros(6))
    obs.initialize(np.zeros(8), np.ones(4))
    with pytest.raises(ValueError, match="interval"):
        obs.correct(np.zeros(8), np.zeros(6), 0.0)
    with pytest.raises(IndexError):
        obs.gain(10)
    with pytest.raises(ValueError):
        obs.compute_derivatives(np.zeros(6), np.zeros(6))
