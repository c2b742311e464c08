"""Initial-pose sweeps: run the four cases from many poses and check the experiment's claims.

The claims are the paper's Fig. 1 made quantitative by this project (issue 8): the paper shows one
run; the thresholds (1 s, 5x, 1.25x) are ours.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from ._simulation import CaseMetrics
from .config import load_scenario
from .experiment import PaperExperiment

__all__ = ["CLAIMS", "CLAIM_CASES", "FLOOR_BAND", "FLOOR_CLAIMS", "PoseOutcome", "check_claims", "claims_of",
           "claim_poses", "evaluate_pose", "sweep", "user_poses", "verdicts_of"]

# The claims' thresholds, in one place for the sweep (check_claims on a run experiment) and a study
# (claims_of on a record's metrics, visp_active.analysis.claims).
CONVERGED_TOLERANCE = 1e-4  #: cases 1, 3 and 4 end with nu_final <= this nu0 (a study's "reached_1e-4")
ESTIMATION_S = 1.0          #: case 1's t_z_10pct at most this
ESTIMATE_FACTOR = 5.0       #: case 2's z_final at least this times case 1's
SERVO_FACTOR = 1.25         #: case 1's t_nu_1pct at most this times case 4's
#: nu within this many nu_floor is at the sensor's floor (CaseMetrics.FLOOR_BAND, the early stop's band too)
FLOOR_BAND = CaseMetrics.FLOOR_BAND

# The claims, each a function of the metrics of the four cases. Case 2 has none on convergence: its
# slow mode is inherent (docs/results.md), its rate is reported as nu_decay_rate. nu_floor is the
# sensor's error at the goal (metrics.json; 0 with exact features, where the thresholds are the
# geometric ones): measured features hold nu near it, so what nu must reach or not exceed is
# measured against it.
_band = f"{FLOOR_BAND:g} nu_floor"
CLAIMS = {
    "cases_1_3_4_converge": f"cases 1, 3 and 4 end with nu_final <= max({CONVERGED_TOLERANCE:.0e} nu0, {_band})"
                            .replace("e-0", "e-"),
    "fast_estimation": f"case 1 reaches |z| < 0.1 |z0| within {ESTIMATION_S:g} s",
    "better_estimate": f"case 2's z_final is at least {ESTIMATE_FACTOR:g} times case 1's",
    "fast_servo": f"case 1's t_nu_reached (nu < max(1 % nu0, {_band}); t_nu_1pct with exact features) is at "
                  f"most {SERVO_FACTOR:g} times case 4's",
    "monotone": f"after the norm phase nu never rises more than {2 * FLOOR_BAND:g} nu_floor above its lowest value "
                "(0 with exact features), the alignment phase runs and is not forced",
}
#: the cases each claim needs
CLAIM_CASES = {"cases_1_3_4_converge": (1, 3, 4), "fast_estimation": (1,), "better_estimate": (1, 2),
               "fast_servo": (1, 4), "monotone": (1,)}
#: the claims whose thresholds are in nu_floor
FLOOR_CLAIMS = ("cases_1_3_4_converge", "fast_servo", "monotone")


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


def verdicts_of(cases: dict[str, dict]) -> dict[str, tuple[bool | None, str | None]]:
    """Each CLAIMS key -> (whether it holds, None) for these cases' metrics (metrics.json's
    "cases", or a study record's), or (None, why) when it cannot be told: a case it needs
    (CLAIM_CASES) did not run, the metrics lack a field it reads (journals written before it), or
    a case's sensor cannot tell its floor."""
    verdicts: dict[str, tuple[bool | None, str | None]] = {}
    for claim, needed in CLAIM_CASES.items():
        missing = [c for c in needed if str(c) not in cases]
        if missing:
            verdicts[claim] = (None, f"case{'s' if len(missing) > 1 else ''} {', '.join(map(str, missing))} did not run")
            continue
        fields = {"nu_floor"} if claim in FLOOR_CLAIMS else set()
        fields |= {"monotone": {"nu_rise_after_norm"}, "fast_servo": {"t_nu_reached"}}.get(claim, set())
        lacking = sorted({f for c in needed for f in fields if f not in cases[str(c)]})
        if lacking:
            verdicts[claim] = (None, f"metrics without {', '.join(lacking)} (written by an older visp-active): run the "
                                     f"batch again into another folder")
            continue
        verdicts[claim] = _verdict(claim, cases)
    return verdicts


def _verdict(claim: str, m: dict[str, dict]) -> tuple[bool | None, str | None]:
    def band(c):  # nu within this of 0 is at the floor (None: the sensor cannot tell its floor)
        floor = m[c]["nu_floor"]
        return None if floor is None else FLOOR_BAND * floor

    if claim == "cases_1_3_4_converge":
        if any(band(c) is None for c in "134"):
            return None, "a case's sensor has no nu_floor"
        return all(m[c]["status"] == "completed" and m[c]["nu_final"] is not None and m[c]["nu0"] is not None
                   and m[c]["nu_final"] <= max(CONVERGED_TOLERANCE * m[c]["nu0"], band(c)) for c in "134"), None
    if claim == "fast_estimation":
        return m["1"]["t_z_10pct"] is not None and m["1"]["t_z_10pct"] <= ESTIMATION_S, None
    if claim == "better_estimate":  # None for a case that could not start (unreachable)
        z1, z2 = m["1"]["z_final"], m["2"]["z_final"]
        return z1 is not None and z2 is not None and z2 >= ESTIMATE_FACTOR * z1, None
    if claim == "fast_servo":
        if band("1") is None or band("4") is None:
            return None, "a case's sensor has no nu_floor"
        t1, t4 = m["1"]["t_nu_reached"], m["4"]["t_nu_reached"]
        return t1 is not None and t4 is not None and t1 <= SERVO_FACTOR * t4, None
    r1 = m["1"]  # monotone: nu_rise_after_norm over every step, in CaseMetrics (no series needed)
    if band("1") is None:
        return None, "case 1's sensor has no nu_floor"
    # the measured nu = |x + e| of a true error |x| that decreases rises at most |e_k| + |e_j|, each within the band
    rise = r1["nu_rise_after_norm"]
    aligned = r1["t_switch"] is not None and r1["t_classical"] is not None and r1["t_classical"] > r1["t_switch"]
    return rise is not None and rise <= 2 * band("1") and aligned and not r1["alignment_forced"], None


def claims_of(cases: dict[str, dict]) -> dict[str, bool | None]:
    """Each CLAIMS key -> whether it holds for these cases' metrics, None when it cannot be told
    (verdicts_of says why)."""
    return {claim: held for claim, (held, _) in verdicts_of(cases).items()}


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
