"""The study statistics (visp_active.analysis.stats) against closed forms, brute force and coverage."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from visp_active.analysis import stats


def test_wilson_matches_its_closed_form_at_published_values():
    # Newcombe (1998), Table I: 81 of 263 -> 0.2553 to 0.3662; 15 of 148 -> 0.0624 to 0.1605 (4 decimals given)
    for (k, n), expected in {(81, 263): (0.2553, 0.3662), (15, 148): (0.0624, 0.1605)}.items():
        low, high = stats.wilson(k, n)
        assert low == pytest.approx(expected[0], abs=5e-5) and high == pytest.approx(expected[1], abs=5e-5)


@given(st.integers(1, 5000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_wilson_is_inside_zero_one_and_holds_the_fraction(kn):
    k, n = kn
    low, high = stats.wilson(k, n)
    assert 0.0 <= low <= k / n <= high <= 1.0
    assert (low == 0.0) == (k == 0) and (high == 1.0) == (k == n)


def test_wilson_refuses_impossible_counts_and_has_no_interval_without_trials():
    assert stats.wilson(0, 0) is None
    for k, n in ((3, 2), (-1, 4)):
        with pytest.raises(ValueError, match="successes"):
            stats.wilson(k, n)


def _brute_force_quantiles(x, q, resamples, rng):
    idx = rng.integers(0, x.size, size=(resamples, x.size))
    return np.percentile(x[idx], q, axis=1)


@pytest.mark.parametrize("n, q", [(7, 50.0), (10, 50.0), (25, 5.0), (40, 95.0), (9, 0.0), (9, 100.0)])
def test_the_order_statistic_draws_are_the_bootstrap_distribution_of_the_quantile(n, q):
    """The draws through Beta order statistics against resampling itself: the two empirical CDFs
    over every value of the sample agree within the Kolmogorov-Smirnov 99.9 % band of two samples
    of this size (1.95 sqrt(2 / m)), so only a wrong distribution fails. Both are rounded to 12
    digits: an interpolated atom computed in another order may differ in its last bit."""
    x = np.sort(np.random.default_rng(n).normal(size=n))
    m = 20000
    ours = stats._resampled_quantiles(x, q, np.random.default_rng(1), m)
    brute = _brute_force_quantiles(x, q, m, np.random.default_rng(2))
    ours, brute = np.sort(np.round(ours, 12)), np.sort(np.round(brute, 12))
    grid = np.union1d(ours, brute)
    gap = np.max(np.abs(np.searchsorted(ours, grid, "right") - np.searchsorted(brute, grid, "right")))
    assert gap / m <= 1.95 * math.sqrt(2 / m)


def test_the_median_interval_covers_the_true_median_at_its_level():
    """Over 400 samples of 60 exponential values, the 95 % interval of the median holds the true
    median (ln 2) in 92 % to 98 % of them: a binomial(400, 0.95) count lies in that band with
    probability 0.995, and the percentile bootstrap of a median is known to be close to its level
    at n = 60."""
    rng = np.random.default_rng(2026)
    hits = 0
    for seed in range(400):
        low, high = stats.quantile_interval(rng.exponential(size=60), 50.0, resamples=2000, seed=seed)
        hits += low <= math.log(2) <= high
    assert 0.92 <= hits / 400 <= 0.98


def test_intervals_are_reproducible_and_hold_the_estimate():
    x = np.random.default_rng(5).lognormal(size=300)
    a, b = stats.describe(x, seed=3), stats.describe(x, seed=3)
    assert a == b
    for name in ("median", "p5", "p95"):
        low, high = a[f"{name}_ci"]
        assert low <= a[name] <= high
    assert stats.describe([])["median"] is None and stats.quantile_interval([]) is None


def test_sign_test_matches_exact_enumeration():
    for plus, minus in ((0, 1), (3, 7), (10, 10), (1, 19), (0, 12)):
        n, k = plus + minus, min(plus, minus)
        exact = min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n)
        d = [1.0] * plus + [-1.0] * minus + [0.0] * 3  # ties are left out
        assert stats.sign_test(d) == pytest.approx(exact, rel=1e-12)
    assert stats.sign_test([0.0, 0.0]) is None
    p = stats.sign_test([1.0] * 600_000 + [-1.0] * 400_000)  # a million pairs: no overflow; p ~ 1e-9000 underflows
    assert p is not None and 0.0 <= p < 1e-100


def test_paired_matches_pairs_and_counts_signs():
    a = np.array([1.0, 2.0, 3.0, np.nan, 5.0])
    b = np.array([2.0, 2.0, 1.0, 1.0, 0.0])
    doc = stats.paired(a, b)
    assert doc["pairs"] == 4 and (doc["below"], doc["above"], doc["equal"]) == (1, 2, 1)
    assert doc["ratio"]["n"] == 3 and doc["ratio"]["median"] == pytest.approx(1.0)  # ratios 0.5, 1, 3 (b = 0 left out)
    with pytest.raises(ValueError, match="pairs must match"):
        stats.paired([1.0], [1.0, 2.0])
