"""Uncertainty of a study's figures: Wilson intervals for fractions, bootstrap intervals for
quantiles, paired comparisons (ratios, differences, the sign test).

The bootstrap here is exact in distribution and cheap: the q-quantile of a resample of n values is
made of one or two of its order statistics, and the k-th smallest of n indices drawn uniformly is
floor(n U_(k)) with U_(k) ~ Beta(k, n + 1 - k), the k-th smallest of n uniforms. Drawing U_(k)
(and U_(k+1) given it) gives each resample's quantile with numpy's linear interpolation without
building the resample: O(resamples) per quantile after one sort, instead of O(resamples n log n).
The draws come from numpy's generator seeded with ``seed``, so a summary is reproducible.
"""
from __future__ import annotations

import math
from statistics import NormalDist
from typing import Iterable, Sequence

import numpy as np

__all__ = ["CONFIDENCE", "RESAMPLES", "finite", "wilson", "quantile_interval", "describe", "sign_test", "paired"]

CONFIDENCE = 0.95  #: every interval's level unless told
RESAMPLES = 4000   #: bootstrap resamples: the interval's ends move by ~1/sqrt(RESAMPLES) of their spread
QUANTILES = {"median": 50.0, "p5": 5.0, "p95": 95.0}


def _z(confidence: float) -> float:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be between 0 and 1 (exclusive), got {confidence!r}")
    return NormalDist().inv_cdf(0.5 + confidence / 2.0)


def finite(values) -> np.ndarray:
    """The finite values of ``values`` as floats: what a median or an ECDF is taken of."""
    x = np.asarray(values, dtype=float)
    return x[np.isfinite(x)]


def wilson(successes: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float] | None:
    """Wilson score interval of a fraction successes / trials (None without trials): unlike the
    normal approximation it stays inside [0, 1] and keeps its coverage near 0 and 1, where success
    rates of a method usually are."""
    if trials < 0 or not 0 <= successes <= trials:
        raise ValueError(f"expected 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return None
    z = _z(confidence)
    p, n = successes / trials, trials
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # the exact ends at 0 and n successes (rounding would leave 1e-17 outside the fraction's range)
    return (0.0 if successes == 0 else max(0.0, centre - half), 1.0 if successes == trials else min(1.0, centre + half))


def _resampled_quantiles(sorted_values: np.ndarray, q: float, rng: np.random.Generator, resamples: int) -> np.ndarray:
    """The q-percentile (numpy's linear interpolation) of ``resamples`` bootstrap resamples of
    ``sorted_values``, drawn through the order statistics of uniforms (module docstring)."""
    n = sorted_values.size
    h = (n - 1) * q / 100.0
    k = int(math.floor(h))  # the resample's (k+1)-th and (k+2)-th smallest values are interpolated
    frac = h - k
    u = rng.beta(k + 1, n - k, size=resamples)  # U_(k+1) of n uniforms
    low = sorted_values[np.minimum((n * u).astype(np.int64), n - 1)]
    if frac == 0.0 or k + 1 >= n:
        return low
    # U_(k+2) given U_(k+1) = u: u plus (1 - u) times the smallest of the n - k - 1 uniforms above it
    v = u + (1.0 - u) * rng.beta(1, n - k - 1, size=resamples)
    high = sorted_values[np.minimum((n * v).astype(np.int64), n - 1)]
    return low + frac * (high - low)


def quantile_interval(values: Iterable[float], q: float = 50.0, confidence: float = CONFIDENCE,
                      resamples: int = RESAMPLES, seed: int = 0) -> tuple[float, float] | None:
    """Percentile-bootstrap interval of the q-percentile of ``values`` (None when empty), seeded."""
    x = np.sort(np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float))
    if x.size == 0:
        return None
    if not np.all(np.isfinite(x)):
        raise ValueError("quantile_interval: the values must be finite")
    if not 0.0 <= q <= 100.0:
        raise ValueError(f"q must be a percentile between 0 and 100, got {q!r}")
    tail = (1.0 - confidence) / 2.0 * 100.0
    _z(confidence)  # the confidence checked
    draws = _resampled_quantiles(x, q, np.random.default_rng(seed), resamples)
    low, high = np.percentile(draws, [tail, 100.0 - tail])
    return float(low), float(high)


def describe(values: Sequence[float] | np.ndarray, confidence: float = CONFIDENCE, seed: int = 0) -> dict:
    """Median, p5 and p95 of ``values`` with their bootstrap intervals ("median_ci", ...), and n."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return {"n": 0, **{k: None for k in QUANTILES}, **{f"{k}_ci": None for k in QUANTILES}}
    doc: dict = {"n": int(x.size)}
    for j, (name, q) in enumerate(QUANTILES.items()):
        doc[name] = float(np.percentile(x, q))
        interval = quantile_interval(x, q, confidence, seed=seed + j)
        doc[f"{name}_ci"] = list(interval)
    return doc


def sign_test(differences: Iterable[float]) -> float | None:
    """Two-sided exact sign test of a paired difference: the p-value of as unbalanced a split of
    the non-zero differences' signs under "each sign equally likely" (None when all are zero)."""
    d = np.asarray(list(differences) if not isinstance(differences, np.ndarray) else differences, dtype=float)
    positive, negative = int(np.sum(d > 0)), int(np.sum(d < 0))
    n = positive + negative
    if n == 0:
        return None
    k = min(positive, negative)
    # P(X <= k) for X ~ Binomial(n, 1/2), summed in log space (n may be a million)
    ks = np.arange(k + 1)
    log_pmf = (math.lgamma(n + 1) - np.array([math.lgamma(i + 1) + math.lgamma(n - i + 1) for i in ks])
               - n * math.log(2.0))
    top = log_pmf.max()
    tail = math.exp(top) * float(np.sum(np.exp(log_pmf - top)))
    return min(1.0, 2.0 * tail)


def paired(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, confidence: float = CONFIDENCE,
           seed: int = 0) -> dict:
    """a against b, matched element by element (pairs with a missing or non-finite value left out):
    the ratio a / b (where b > 0) and the difference a - b, each described (median, p5, p95 with
    intervals), how many pairs have a below, above or equal to b, and the sign test's p-value."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired: {a.size} values against {b.size}; the pairs must match")
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    positive = b > 0
    diff = a - b
    return {"pairs": int(a.size), "ratio": describe(a[positive] / b[positive], confidence, seed),
            "difference": describe(diff, confidence, seed + 10),
            "below": int(np.sum(diff < 0)), "above": int(np.sum(diff > 0)), "equal": int(np.sum(diff == 0)),
            "sign_test_p": sign_test(diff)}
