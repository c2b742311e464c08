"""The paper's four-case experiment (Sect. IV) as an object: run(), metrics(), plot_*(), save()."""
from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from . import _io
from ._core import Case, CaseSimulation, Scenario
from .config import load_scenario, scenario_to_toml
from .results import CASE_COLORS, CASE_NAMES, CaseResult

__all__ = ["PaperExperiment"]

MODES = ("geometric",)


class PaperExperiment:
    """Cases 1 (active), 2 (observer), 3 (constant), 4 (truth) from the same initial conditions.

    >>> exp = PaperExperiment().run()
    >>> exp.results[1].nu          # numpy array, one sample per control step
    >>> exp.plot_fig1("fig1.png")

    The loops run in C++ (one thread per case, the GIL released); Python stores and plots.
    """

    CASES = (1, 2, 3, 4)

    def __init__(self, scenario: Scenario | None = None, mode: str = "geometric"):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
        self.scenario = scenario if scenario is not None else Scenario()
        self.scenario.validate()
        self.mode = mode
        self.results: dict[int, CaseResult] = {}

    @classmethod
    def from_config(cls, path: str | Path | None = None, *, initial_pose: Sequence[float] | None = None,
                    mode: str = "geometric") -> "PaperExperiment":
        """From a TOML file (keys as in data/paper.toml; missing keys keep the paper's values)."""
        return cls(load_scenario(path, initial_pose=initial_pose), mode=mode)

    def run(self, cases: Iterable[int] = CASES) -> "PaperExperiment":
        """Simulates the cases; results land in ``self.results`` keyed by case number."""
        cases = tuple(cases)
        for c in cases:
            if c not in CASE_NAMES:
                raise ValueError(f"unknown case {c!r}: expected some of 1, 2, 3, 4")
        sims = {c: CaseSimulation(self.scenario, Case(c)) for c in cases}
        with ThreadPoolExecutor(max_workers=len(cases)) as pool:
            logs = dict(zip(cases, pool.map(lambda c: sims[c].run(), cases)))
        self.results.update({c: CaseResult.from_log(c, logs[c]) for c in cases})
        return self

    def _require(self) -> None:
        if not self.results:
            raise RuntimeError("no results yet: call run() first")

    def metrics(self) -> dict:
        """The metrics.json document: mode, dt, duration and one entry per case."""
        self._require()
        return {
            "mode": self.mode,
            "dt": self.scenario.dt,
            "duration": self.scenario.duration,
            "cases": {str(c): r.metrics() for c, r in sorted(self.results.items())},
        }

    def plot_fig1(self, path: str | Path | None = None):
        """The paper's Fig. 1: (a) nu(t), (b) |z(t)|; the switch from (4) to (3) as a dashed blue line.

        Returns the matplotlib Figure; with ``path``, also writes it (atomically).
        """
        self._require()
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True, constrained_layout=True)
        for c, r in sorted(self.results.items()):
            label = f"{c}: {r.name}"
            axes[0].plot(r.t, r.nu, color=CASE_COLORS[c], label=label, lw=1.4)
            axes[1].plot(r.t, r.z_norm, color=CASE_COLORS[c], label=label, lw=1.4)
        switch = self.results.get(1)
        for ax in axes:
            if switch is not None and switch.t_switch is not None:
                ax.axvline(switch.t_switch, color=CASE_COLORS[1], ls="--", lw=1, label="switch (4)→(3)")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(r"$\nu = \|e\|$")
        axes[0].set_title(r"(a) error norm $\nu(t)$")
        axes[1].set_ylabel(r"$\|z\| = \|\chi - \hat\chi\|$ (1/m)")
        axes[1].set_title(r"(b) structure estimation error $\|z(t)\|$")
        axes[1].set_xlabel("t (s)")
        axes[0].legend(loc="upper right", fontsize=8)
        if path is not None:
            with _io.atomic_path(path) as tmp:
                fig.savefig(tmp, dpi=120, format=Path(path).suffix.lstrip(".") or "png")
            plt.close(fig)
        return fig

    def plot_twist(self, path: str | Path | None = None):
        """Linear and angular speed of the camera per case."""
        self._require()
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True, constrained_layout=True)
        for c, r in sorted(self.results.items()):
            axes[0].plot(r.t, np.linalg.norm(r.u[:, :3], axis=1), color=CASE_COLORS[c], label=f"{c}: {r.name}")
            axes[1].plot(r.t, np.linalg.norm(r.u[:, 3:], axis=1), color=CASE_COLORS[c])
        axes[0].set_ylabel("|v| (m/s)")
        axes[1].set_ylabel("|ω| (rad/s)")
        axes[1].set_xlabel("t (s)")
        axes[0].legend(fontsize=8)
        if path is not None:
            with _io.atomic_path(path) as tmp:
                fig.savefig(tmp, dpi=120, format="png")
            plt.close(fig)
        return fig

    def write_csv(self, path: str | Path) -> None:
        """One row per case and step: case,t,nu,z_norm,phase,active,vx,vy,vz,wx,wy,wz."""
        self._require()
        header = "case,t,nu,z_norm,phase,active,vx,vy,vz,wx,wy,wz"
        with _io.atomic_path(path) as tmp, open(tmp, "w") as f:
            f.write(header + "\n")
            for c, r in sorted(self.results.items()):
                block = np.column_stack([np.full(len(r.t), c), r.t, r.nu, r.z_norm, r.phase, r.active, r.u])
                np.savetxt(f, block, delimiter=",", fmt=["%d", "%.6f", "%.9e", "%.9e", "%d", "%d"] + ["%.9e"] * 6)

    def save(self, out_dir: str | Path) -> dict[str, Path]:
        """Writes metrics.json, cases.csv, fig1.png and scenario.toml (the effective settings) to out_dir."""
        self._require()
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {name: out / name for name in ("scenario.toml", "metrics.json", "cases.csv", "fig1.png")}
        _io.write_text(paths["scenario.toml"], scenario_to_toml(self.scenario))
        _io.write_text(paths["metrics.json"], json.dumps(_json_safe(self.metrics()), indent=2) + "\n")
        self.write_csv(paths["cases.csv"])
        self.plot_fig1(paths["fig1.png"])
        return paths


def _json_safe(obj):
    """NaN and infinities become null: JSON has no such numbers."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
