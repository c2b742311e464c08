"""Per-case results as numpy arrays, and the metrics the issue tracker and the paper use."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._core import Phase
from ._simulation import CaseLog, CaseMetrics

__all__ = ["CaseResult", "CASE_NAMES", "CASE_COLORS"]

CASE_NAMES = {1: "active", 2: "observer", 3: "constant", 4: "truth"}
CASE_COLORS = {1: "tab:blue", 2: "tab:red", 3: "tab:green", 4: "black"}  # the paper's Fig. 1


def _finite_or_none(x: float) -> float | None:
    return None if x is None or math.isnan(x) else float(x)


@dataclass(frozen=True)
class CaseResult:
    """One case's time histories (one row per control step) and outcome."""

    case: int
    t: np.ndarray          #: (K+1,) s
    nu: np.ndarray         #: (K+1,) error norm |s - s*| of the last measured features
    nu_true: np.ndarray    #: (K+1,) error norm of the exact projection
    z_norm: np.ndarray     #: (K+1,) |chi - chi_hat|, chi_hat being what the law uses
    phase: np.ndarray      #: (K+1,) 0 norm (4), 1 align, 2 classical (3)
    active: np.ndarray     #: (K+1,) 1 while the active term is on
    frame: np.ndarray      #: (K+1,) 1 where a new measurement came in
    indicator: np.ndarray  #: (K+1,) activation indicator (case 1; NaN otherwise)
    u: np.ndarray          #: (K+1, 6) twist (v, w) in the camera frame
    s: np.ndarray          #: (K+1, 2N) features the law used (measured or predicted)
    s_true: np.ndarray     #: (K+1, 2N) exact projection
    chi: np.ndarray        #: (K+1, N) true inverse depths
    chi_hat: np.ndarray    #: (K+1, N) inverse depths the law uses
    pose: np.ndarray       #: (K+1, 6) cMo as (t, theta-u) in metres and radians
    joints: np.ndarray     #: (K+1, 6) joint positions (rad); (0, 6) for the free camera
    joint_margins: np.ndarray  #: (K+1, 6) distance of each joint to its nearest limit (rad)
    min_joint_margin: float | None  #: smallest joint margin over the run, the final pose included (rad)
    min_margin_joint: int | None    #: its joint, 1 to 6
    robot: str             #: "free_camera" or "viper850"
    figures: CaseMetrics    #: the C++ metrics accumulated at every step
    status: str
    message: str
    t_switch: float | None
    t_classical: float | None
    alignment_forced: bool
    t_lost: float | None
    frames: int = 0        #: frames taken (image mode)
    detections: int = 0    #: frames in which the tag was found

    @property
    def name(self) -> str:
        return CASE_NAMES[self.case]

    @classmethod
    def from_log(cls, case: int, log: CaseLog, frames: int = 0, detections: int = 0) -> "CaseResult":
        return cls(case=case, t=log.t, nu=log.nu, nu_true=log.nu_true, z_norm=log.z_norm, phase=log.phase,
                   active=log.active, frame=log.frame, indicator=log.indicator, u=log.u, s=log.s,
                   s_true=log.s_true, chi=log.chi, chi_hat=log.chi_hat, pose=log.pose, joints=log.joints,
                   joint_margins=log.joint_margins, min_joint_margin=_finite_or_none(log.min_joint_margin),
                   min_margin_joint=log.min_margin_joint + 1 if log.min_margin_joint >= 0 else None,
                   robot=log.robot, figures=log.metrics, status=log.status,
                   message=log.message, t_switch=_finite_or_none(log.t_switch),
                   t_classical=_finite_or_none(log.t_classical), alignment_forced=log.alignment_forced,
                   t_lost=_finite_or_none(log.t_lost), frames=frames, detections=detections)

    def metrics(self) -> dict:
        """The metrics.json entry, computed in C++ at every step (CaseMetrics), so the same whether
        or not the series are kept: nu0, nu_final, t_nu_1pct (first nu < 1 % nu0), z0, z_final,
        t_z_10pct (first |z| < 10 % |z0|; 0 when z0 = 0), t_switch (law (4) left), v_max, w_max,
        nu_decay_rate, early_stop, status, ...; None for "never" or "not available"."""
        m = self.figures
        return {
            "name": self.name,
            "nu0": _finite_or_none(m.nu0),
            "nu_final": _finite_or_none(m.nu_final),
            "nu_true_final": _finite_or_none(m.nu_true_final),
            "t_nu_1pct": _finite_or_none(m.t_nu_1pct),
            "t_nu_reached": _finite_or_none(m.t_nu_reached),
            "z0": _finite_or_none(m.z0),
            "z_final": _finite_or_none(m.z_final),
            "t_z_10pct": _finite_or_none(m.t_z_10pct),
            "t_z_20pct": _finite_or_none(m.t_z_20pct),
            "z_3s": _finite_or_none(m.z_3s),
            "t_switch": self.t_switch,
            "t_classical": self.t_classical,
            "alignment_forced": self.alignment_forced,
            "t_active_end": _finite_or_none(m.t_active_end),
            "v_max": m.v_max,
            "w_max": m.w_max,
            "t_end": _finite_or_none(m.t_end),
            "nu_decay_rate": _finite_or_none(m.nu_decay_rate),
            "early_stop": m.early_stop,
            "converged": m.converged,
            "nu_monotone_after_norm": m.nu_monotone_after_norm,
            "nu_rise_after_norm": _finite_or_none(m.nu_rise_after_norm),
            "nu_floor": _finite_or_none(m.nu_floor),
            "bounded_periods": m.bounded_periods,
            "excitation_fallbacks": m.excitation_fallbacks,
            "robot": self.robot,
            "joint_margin_min_deg": None if self.min_joint_margin is None else math.degrees(self.min_joint_margin),
            "joint_margin_joint": self.min_margin_joint,
            "t_lost": self.t_lost,
            "frames": self.frames,
            "detections": self.detections,
            "status": self.status,
            "message": self.message,
        }

    def after_norm_phase(self) -> slice:
        """Samples from the first one outside law (4) on (empty outside case 1 if never switched)."""
        outside = np.nonzero(self.phase != int(Phase.NORM))[0]
        return slice(int(outside[0]) if outside.size else len(self.t), None)
