"""Initial-pose sweeps: run the four cases from many poses and check the experiment's claims.

The claims are the paper's Fig. 1 made quantitative by this project (issue 8): the paper shows one
run; the thresholds (1 s, 5x, 1.25x) are ours.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from .config import load_scenario
from .experiment import PaperExperiment

__all__ = ["CLAIMS", "CLAIM_CASES", "PoseOutcome", "check_claims", "claims_of", "claim_poses", "evaluate_pose", "sweep",
           "user_poses"]

# The claims' thresholds, in one place for the sweep (check_claims on a run experiment) and a study
# (claims_of on a record's metrics, visp_active.analysis.claims).
CONVERGED_TOLERANCE = 1e-4  #: cases 1, 3 and 4 end with nu_final <= this nu0 (a study's "reached_1e-4")
ESTIMATION_S = 1.0          #: case 1's t_z_10pct at most this
ESTIMATE_FACTOR = 5.0       #: case 2's z_final at least this times case 1's
SERVO_FACTOR = 1.25         #: case 1's t_nu_1pct at most this times case 4's

# The claims, each a function of the metrics of the four cases. Case 2 has none on convergence: its
# slow mode is inherent (docs/results.md), its rate is reported as nu_decay_rate.
CLAIMS = {
    "cases_1_3_4_converge": f"cases 1, 3 and 4 end with nu_final <= {CONVERGED_TOLERANCE:.0e} nu0".replace("e-0", "e-"),
    "fast_estimation": f"case 1 reaches |z| < 0.1 |z0| within {ESTIMATION_S:g} s",
    "better_estimate": f"case 2's z_final is at least {ESTIMATE_FACTOR:g} times case 1's",
    "fast_servo": f"case 1's t_nu_1pct is at most {SERVO_FACTOR:g} times case 4's",
    "monotone": "nu decreases monotonically after the norm phase, the alignment phase runs and is not forced",
}
#: the cases each claim needs
CLAIM_CASES = {"cases_1_3_4_converge": (1, 3, 4), "fast_estimation": (1,), "better_estimate": (1, 2),
               "fast_servo": (1, 4), "monotone": (1,)}


def user_poses(count: int = 16, seed: int = 2026) -> list[list[float]]:
    """Initial poses a user would try: the extremes of up to 45 deg about the optical axis, 20 deg of
    tilt and a few cm of offset, then ``count`` poses drawn uniformly in that box (fixed seed).

    Each pose is [tx, ty, tz, rx, ry, rz] in metres and degrees, as --initial-pose takes it.
    """
    corners = [
        [0.0, 0.0, 0.6, 0.0, 0.0, 45.0],
        [0.0, 0.0, 0.6, 0.0, 0.0, -45.0],
        [0.04, 0.0, 0.65, 20.0, 0.0, 0.0],
        [0.0, -0.04, 0.65, 0.0, 20.0, 0.0],
        [-0.05, 0.05, 0.7, 14.0, -14.0, 45.0],
        [0.05, 0.05, 0.55, -14.0, -14.0, -45.0],
    ]
    rng = np.random.default_rng(seed)
    lo = np.array([-0.05, -0.05, 0.55, -20.0, -20.0, -45.0])
    hi = np.array([0.05, 0.05, 0.8, 20.0, 20.0, 45.0])
    drawn = [[round(float(x), 4) for x in rng.uniform(lo, hi)] for _ in range(count)]
    return corners + drawn


def claim_poses() -> list[list[float]]:
    """user_poses() and the pure rotations about the optical axis of +-30 deg (+-45 are corners)."""
    return user_poses() + [[0.0, 0.0, 0.6, 0.0, 0.0, 30.0], [0.0, 0.0, 0.6, 0.0, 0.0, -30.0]]


@dataclass(frozen=True)
class PoseOutcome:
    pose: tuple[float, ...]
    metrics: dict           #: metrics.json's "cases"
    claims: dict[str, bool]  #: CLAIMS key -> holds

    @property
    def all_hold(self) -> bool:
        return all(self.claims.values())


def claims_of(cases: dict[str, dict]) -> dict[str, bool | None]:
    """Each CLAIMS key -> whether it holds for these cases' metrics (metrics.json's "cases", or a
    study record's), or None when it cannot be told: a case it needs (CLAIM_CASES) did not run,
    or, for "monotone", case 1's metrics lack nu_monotone_after_norm (journals written before it)."""
    def ran(claim):
        return all(str(c) in cases for c in CLAIM_CASES[claim])

    def converged(m):
        return m["status"] == "completed" and m["nu_final"] is not None and m["nu0"] is not None \
            and m["nu_final"] <= CONVERGED_TOLERANCE * m["nu0"]

    m = cases
    holds: dict[str, bool | None] = dict.fromkeys(CLAIMS)
    if ran("cases_1_3_4_converge"):
        holds["cases_1_3_4_converge"] = all(converged(m[c]) for c in "134")
    if ran("fast_estimation"):
        holds["fast_estimation"] = m["1"]["t_z_10pct"] is not None and m["1"]["t_z_10pct"] <= ESTIMATION_S
    if ran("better_estimate"):  # None for a case that could not start (unreachable)
        z1, z2 = m["1"]["z_final"], m["2"]["z_final"]
        holds["better_estimate"] = z1 is not None and z2 is not None and z2 >= ESTIMATE_FACTOR * z1
    if ran("fast_servo"):
        t1, t4 = m["1"]["t_nu_1pct"], m["4"]["t_nu_1pct"]
        holds["fast_servo"] = t1 is not None and t4 is not None and t1 <= SERVO_FACTOR * t4
    if ran("monotone") and m["1"].get("nu_monotone_after_norm") is not None:
        r1 = m["1"]  # nu_monotone_after_norm: over every step, in CaseMetrics (no series needed)
        aligned = r1["t_switch"] is not None and r1["t_classical"] is not None and r1["t_classical"] > r1["t_switch"]
        holds["monotone"] = r1["nu_monotone_after_norm"] and aligned and not r1["alignment_forced"]
    return holds


def check_claims(exp: PaperExperiment) -> dict[str, bool | None]:
    """Each CLAIMS key -> whether it holds for the cases of a run experiment (claims_of its
    metrics; None for a claim whose cases did not run)."""
    return claims_of(exp.metrics()["cases"])


def evaluate_pose(pose: Sequence[float], config=None) -> PoseOutcome:
    """Runs the four cases from ``pose`` and checks each claim."""
    exp = PaperExperiment(load_scenario(config, initial_pose=pose)).run()
    return PoseOutcome(tuple(pose), exp.metrics()["cases"], check_claims(exp))


def sweep(poses: Iterable[Sequence[float]], config=None) -> list[PoseOutcome]:
    return [evaluate_pose(p, config) for p in poses]
