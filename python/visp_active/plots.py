"""Figures of the paper's experiment: Fig. 1, twists, camera and image trajectories, annotated frames."""
from __future__ import annotations

import functools
import threading
from pathlib import Path

import numpy as np

from . import _io
from ._simulation import Scenario
from .results import CASE_COLORS, CaseResult


# matplotlib's font cache and its mathtext parser are not thread-safe (two threads drawing at once
# get a ParseException or a mixed figure): every figure of visp-active is drawn and written under
# this one process-wide lock (reentrant: a figure may draw another's parts).
FIGURE_LOCK = threading.RLock()


def drawing(function):
    """Runs a figure function under FIGURE_LOCK: the one way visp-active draws."""
    @functools.wraps(function)
    def locked(*args, **kwargs):
        with FIGURE_LOCK:
            return function(*args, **kwargs)

    return locked


def new_figure(path, **kwargs):
    """A figure for ``path`` drawn by Agg alone (no pyplot: nothing global, nothing to close), or an
    interactive pyplot figure when there is no path."""
    if path is None:
        import matplotlib.pyplot as plt

        return plt.figure(**kwargs)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def finish_figure(fig, path, dpi=120):
    if path is not None:
        with _io.atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
    return fig


def decimated(t: np.ndarray, y: np.ndarray, columns: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """The samples a line ``columns`` pixels wide can show: in each of ``columns`` equal runs of
    samples the smallest and the largest, in time order, and the first and last samples exactly, so
    that the drawn envelope, every peak and the final value are those of the full series."""
    n = len(t)
    run = n // columns
    if run < 4:
        return t, y
    body = (n - 2) // run * run
    blocks = y[1:1 + body].reshape(-1, run)
    start = 1 + np.arange(blocks.shape[0]) * run
    low, high = start + blocks.argmin(axis=1), start + blocks.argmax(axis=1)
    keep = np.unique(np.concatenate([[0], low, high, np.arange(1 + body, n)]))
    return t[keep], y[keep]


@drawing
def fig1(results: dict[int, CaseResult], path=None):
    """(a) nu(t), (b) |z(t)|; cases in blue, red, green, black; case 1 leaving law (4) dashed blue
    (the alignment phase follows, then (3)). A saved figure draws each line decimated (see
    decimated) to what its 840 pixels can show."""
    # Fixed margins: a layout engine measures every tick label of both panels (0.4 s) to find the same.
    fig = new_figure(path, figsize=(7, 6))
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.08, top=0.95, hspace=0.22)
    axes = fig.subplots(2, 1, sharex=True)
    shown = (lambda t, y: decimated(t, y)) if path is not None else (lambda t, y: (t, y))
    for c, r in sorted(results.items()):
        label = f"{c}: {r.name}"
        axes[0].plot(*shown(r.t, r.nu), color=CASE_COLORS[c], label=label, lw=1.4)
        axes[1].plot(*shown(r.t, r.z_norm), color=CASE_COLORS[c], label=label, lw=1.4)
    switch = results.get(1)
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
    return finish_figure(fig, path)


@drawing
def twist(results: dict[int, CaseResult], path=None):
    """Linear and angular speed of the camera per case."""
    fig = new_figure(path, figsize=(7, 5), constrained_layout=True)
    axes = fig.subplots(2, 1, sharex=True)
    for c, r in sorted(results.items()):
        axes[0].plot(r.t, np.linalg.norm(r.u[:, :3], axis=1), color=CASE_COLORS[c], label=f"{c}: {r.name}")
        axes[1].plot(r.t, np.linalg.norm(r.u[:, 3:], axis=1), color=CASE_COLORS[c])
    axes[0].set_ylabel("|v| (m/s)")
    axes[1].set_ylabel("|ω| (rad/s)")
    axes[1].set_xlabel("t (s)")
    axes[0].legend(fontsize=8)
    return finish_figure(fig, path)


def rotation_from_theta_u(tu: np.ndarray) -> np.ndarray:
    """Rotation of a theta-u vector (radians), by ViSP (vpThetaUVector -> vpRotationMatrix)."""
    return Scenario.pose_from_degrees(0, 0, 0, *np.degrees(tu))[:3, :3]


def camera_positions(pose: np.ndarray) -> np.ndarray:
    """Camera centres in the object frame, -R^T t, from logged cMo rows (t, theta-u)."""
    return np.array([-rotation_from_theta_u(p[3:]).T @ p[:3] for p in pose])


@drawing
def trajectories(results: dict[int, CaseResult], points: np.ndarray, s_star: np.ndarray, camera, path=None):
    """Left: camera paths of the cases around the target; right: image paths of the corners."""
    fig = new_figure(path, figsize=(12, 5.2), constrained_layout=True)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    square = np.vstack([points, points[:1]])
    ax3.plot(square[:, 0], square[:, 1], square[:, 2], color="grey", lw=2, label="target")
    for c, r in sorted(results.items()):
        xyz = camera_positions(r.pose[::20])
        ax3.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color=CASE_COLORS[c], label=f"{c}: {r.name}")
        ax3.scatter(*xyz[0], color=CASE_COLORS[c], marker="o", s=12)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.invert_zaxis()
    ax3.set_title("camera paths (object frame)")
    ax3.legend(fontsize=8)
    ax = fig.add_subplot(1, 2, 2)

    def pixels(s):
        return camera.px * s[..., 0::2] + camera.u0, camera.py * s[..., 1::2] + camera.v0

    for c, r in sorted(results.items()):
        u, v = pixels(r.s_true)
        ax.plot(u, v, color=CASE_COLORS[c], lw=1)
    u, v = pixels(s_star)
    ax.scatter(u, v, marker="x", color="black", s=60, zorder=5, label="desired")
    ax.set_xlim(0, camera.width)
    ax.set_ylim(camera.height, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_title("image paths of the four corners")
    ax.legend(fontsize=8)
    return finish_figure(fig, path)


@drawing
def annotated_frame(image: np.ndarray, detected: np.ndarray | None, desired: np.ndarray, title: str, path=None):
    """A camera frame with the detected (red circles) and desired (green crosses) corners, in pixels."""
    h, w = image.shape
    fig = new_figure(path, figsize=(w / 100, h / 100), dpi=100)
    ax = fig.subplots()
    fig.subplots_adjust(0, 0, 1, 1)
    ax.imshow(image, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
    ax.scatter(desired[:, 0], desired[:, 1], marker="+", s=120, color="lime", label="desired")
    if detected is not None:
        ax.scatter(detected[:, 0], detected[:, 1], marker="o", s=80, facecolors="none", edgecolors="red",
                   label="detected")
    ax.text(5, 15, title, color="yellow", fontsize=9)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_axis_off()
    return finish_figure(fig, path, dpi=100)


POINT_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray")


@drawing
def replay(result, path=None):
    """A replayed sequence (recording.ReplayResult): (a) chi_hat per point against the truth of
    poses.csv (dashed), (b) the excitation sigma^2, shaded where the active term was on, (c) |v| and
    (d) |w| of the commands against the executed twist. Lines decimated as in fig1."""
    fig = new_figure(path, figsize=(7, 8))
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.06, top=0.96, hspace=0.3)
    axes = fig.subplots(4, 1, sharex=True)
    shown = (lambda t, y: decimated(t, y)) if path is not None else (lambda t, y: (t, y))
    t = result.t
    for i in range(result.chi_hat.shape[1]):
        color = POINT_COLORS[i % len(POINT_COLORS)]
        axes[0].plot(*shown(t, result.chi_hat[:, i]), color=color, lw=1.3, label=f"point {i}")
        if result.has_truth:
            axes[0].plot(*shown(t, result.chi[:, i]), color=color, lw=1, ls="--")
    axes[0].set_ylabel(r"$\hat\chi_i$ (1/m)")
    # y given: matplotlib then keeps the titles where they are instead of measuring every tick label to
    # lift them clear of a top axis there is none of (a third of the figure's time)
    axes[0].set_title(r"(a) estimated inverse depths" + (" (dashed: the truth, poses.csv)" if result.has_truth else ""),
                      y=1)
    axes[0].legend(loc="lower right", fontsize=7, ncol=2)
    axes[1].plot(*shown(t, result.sigma_squared), color="black", lw=1.2)
    axes[1].fill_between(t, 0, 1, where=result.active.astype(bool), transform=axes[1].get_xaxis_transform(),
                         color="tab:blue", alpha=0.15, lw=0, label="active term on")
    axes[1].set_ylabel(r"$\sigma^2$")
    axes[1].set_title(r"(b) excitation $\sigma^2(t)$", y=1)
    axes[1].legend(loc="upper right", fontsize=7)
    for ax, cols, unit, name in ((axes[2], slice(0, 3), "m/s", "|v|"), (axes[3], slice(3, 6), "rad/s", "|ω|")):
        ax.plot(*shown(t, np.linalg.norm(result.command[:, cols], axis=1)), color="tab:red", lw=1.2,
                label="command (would have sent)")
        ax.plot(*shown(t, np.linalg.norm(result.twist[:, cols], axis=1)), color="black", lw=1, ls="--",
                label="executed (twists.csv)")
        ax.set_ylabel(f"{name} ({unit})")
        ax.legend(loc="upper right", fontsize=7)
    axes[2].set_title("(c) linear speed: the command against the executed twist", y=1)
    axes[3].set_title("(d) angular speed", y=1)
    axes[3].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    return finish_figure(fig, path)
