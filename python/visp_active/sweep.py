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

__all__ = ["CLAIMS", "PoseOutcome", "check_claims", "claim_poses", "evaluate_pose", "sweep", "user_poses"]

# The claims, each a function of the metrics of the four cases. Case 2 has none on convergence: its
# slow mode is inherent (docs/results.md), its rate is reported as nu_decay_rate.
CLAIMS = {
    "cases_1_3_4_converge": "cases 1, 3 and 4 end with nu_final <= 1e-4 nu0",
    "fast_estimation": "case 1 reaches |z| < 0.1 |z0| within 1.0 s",
    "better_estimate": "case 2's z_final is at least 5 times case 1's",
    "fast_servo": "case 1's t_nu_1pct is at most 1.25 times case 4's",
    "monotone": "nu decreases monotonically after the norm phase, the alignment phase runs and is not forced",
}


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


def check_claims(exp: PaperExperiment) -> dict[str, bool]:
    """Each CLAIMS key -> whether it holds for the four cases of a run experiment."""
    m = exp.metrics()["cases"]
    r1 = exp.results[1]
    tail = r1.nu[r1.after_norm_phase()]
    t1, t4 = m["1"]["t_nu_1pct"], m["4"]["t_nu_1pct"]
    aligned = r1.t_switch is not None and r1.t_classical is not None and r1.t_classical > r1.t_switch
    z1, z2 = m["1"]["z_final"], m["2"]["z_final"]  # None for a case that could not start (unreachable)
    return {
        "cases_1_3_4_converge": all(m[c]["status"] == "completed" and m[c]["nu_final"] <= 1e-4 * m[c]["nu0"]
                                    for c in "134"),
        "fast_estimation": m["1"]["t_z_10pct"] is not None and m["1"]["t_z_10pct"] <= 1.0,
        "better_estimate": z1 is not None and z2 is not None and z2 >= 5 * z1,
        "fast_servo": t1 is not None and t4 is not None and t1 <= 1.25 * t4,
        "monotone": tail.size > 0 and bool(np.all(np.diff(tail) <= 0)) and aligned and not r1.alignment_forced,
    }


def evaluate_pose(pose: Sequence[float], config=None) -> PoseOutcome:
    """Runs the four cases from ``pose`` and checks each claim."""
    exp = PaperExperiment(load_scenario(config, initial_pose=pose)).run()
    return PoseOutcome(tuple(pose), exp.metrics()["cases"], check_claims(exp))


def sweep(poses: Iterable[Sequence[float]], config=None) -> list[PoseOutcome]:
    return [evaluate_pose(p, config) for p in poses]
