"""summary.png: the ECDFs of a study's times and depth errors and its converged fractions, per
case or per value (or quartile) of a varied key, drawn at the size a paper prints them."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..config import ConfigError, short
from ..results import CASE_COLORS, CASE_NAMES
from ..studies.spec import StudySpec, chooser
from ..studies.table import never_is_duration
from . import stats

__all__ = ["DPI", "FONT_PT", "LABEL_PT", "WIDTH_IN", "factor", "plot_summary"]

WIDTH_IN = 3.5  # one column of a two-column paper: the figure is drawn at the size it is printed
FONT_PT = 7.0   # the smallest text at that size (tick labels, legends); labels and titles 7.5 pt
LABEL_PT = 7.5
DPI = 200       # summary.png: 700 pixels wide
MAX_GROUPS = 10  # --by: the most values drawn in colours one can tell apart
LEFT_IN, RIGHT_IN, GAP_IN = 0.56, 0.16, 0.22  # the y tick labels and label; the last x tick label; edge labels
TICKS_IN, PAD_IN = 0.16, 0.06  # x tick labels (a log axis' 10^-5 is the tallest), and between texts


def factor(spec: StudySpec, frame, by: str, what: str = "the study") -> tuple[list[str], np.ndarray, bool]:
    """--by KEY over a results table (results_frame, or compare's): the groups' labels, the group
    of each row of ``frame`` (0, 1, ...) and whether the groups are in an order. A list's or a
    grid's values are the groups (at most MAX_GROUPS); a number drawn in a box, or a vector's
    component ("poses.initial[2]"), is cut at its quartiles over the scenarios (fewer groups
    when values repeat). ConfigError naming --by and ``what`` for a key that is not varied."""
    import pandas as pd

    key, _, rest = by.partition("[")
    dist = spec.vary.get(key)
    if dist is None:
        raise ConfigError(f"--by {short(by)}: not a varied key of {what} (varied: "
                          f"{', '.join(sorted(spec.vary)) or 'none'})")
    if rest and (not rest.endswith("]") or not rest[:-1].isdigit()):
        raise ConfigError(f"--by {short(by)}: expected KEY, or KEY[i] for a vector's component i")
    if "low" not in dist:
        if rest:
            raise ConfigError(f"--by {short(by)}: '{key}' is a choice or a grid; give it whole")
        values = dist.get("values") or dist.get("grid")
        if len(values) > MAX_GROUPS:
            raise ConfigError(f"--by {short(by)}: {len(values)} values, more than the {MAX_GROUPS} colours one can "
                              f"tell apart")
        choose = chooser(dist)
        firsts = frame.drop_duplicates("scenario")
        if key in frame:
            picked = dict(zip(firsts["scenario"], map(choose, firsts[key].map(_plain))))
        else:  # a vector or a list of points: one column per component, the value back from them
            columns = [c for c in frame.columns if c.startswith(key + "[")]
            picked = {i: choose([_plain(v) for v in row])
                      for i, row in zip(firsts["scenario"], firsts[columns].itertuples(index=False))}
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        return [_label(v) for v in values], frame["scenario"].map(picked).to_numpy(int), numbers
    if isinstance(dist["low"], list) != bool(rest) or (rest and by not in frame):
        size = len(dist["low"]) if isinstance(dist["low"], list) else 0
        raise ConfigError(f"--by {short(by)}: '{key}' is a vector of {size}; give one component, {key}[0] to "
                          f"{key}[{size - 1}]" if size else f"--by {short(by)}: '{key}' is a number; give it whole")
    per_scenario = frame.groupby("scenario")[by].first()
    bins = pd.qcut(per_scenario, 4, duplicates="drop")  # fewer than 4 when values repeat (a tiny study)
    labels = [f"Q{j + 1} [{iv.left:.3g}, {iv.right:.3g}]" for j, iv in enumerate(bins.cat.categories)]
    return labels, frame["scenario"].map(bins.cat.codes).to_numpy(int), True


def _plain(value):
    """A table's cell as the record held it: parquet gives a list back as an array."""
    return value.tolist() if hasattr(value, "tolist") else value


def _label(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    text = value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))
    return text if len(text) <= 24 else text[:23] + "…"


def _renderer(fig):
    canvas = fig.canvas
    return canvas.get_renderer() if hasattr(canvas, "get_renderer") else fig._get_renderer()


def _fitted(renderer, text: str, width_in: float, size: float, dpi: float) -> str:
    """``text`` broken at spaces into lines no wider than ``width_in`` at ``size`` points."""
    from matplotlib.font_manager import FontProperties

    prop = FontProperties(size=size)
    lines: list[str] = []
    for word in text.split(" "):
        trial = f"{lines[-1]} {word}" if lines else word
        if lines and renderer.get_text_width_height_descent(trial, prop, ismath=False)[0] / dpi <= width_in:
            lines[-1] = trial
        else:
            lines.append(word)
    return "\n".join(lines)


def _text_in(text: str | None, size: float) -> float:
    """The height of ``text``'s lines at ``size`` points, in inches (matplotlib's 1.2 line spacing)."""
    return 0.0 if not text else (text.count("\n") + 1) * size * 1.2 / 72


def _legend(fig, renderer, handles, labels, title=None) -> float:
    """A legend across the top of the figure, in as many columns as fit its width; returns its height (in)."""
    width = fig.get_figwidth() - 0.1
    for columns in range(len(labels), 0, -1):
        legend = fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1.0), ncol=columns,
                            fontsize=FONT_PT, title=title, title_fontsize=FONT_PT, frameon=False,
                            handlelength=1.6, columnspacing=1.0, borderaxespad=0.2)
        box = legend.get_window_extent(renderer)
        if box.width / fig.dpi <= width or columns == 1:
            return box.height / fig.dpi
        legend.remove()
    return 0.0


def _columns(count: int) -> list[tuple[float, float]]:
    """``count`` panels side by side: (left, width) as fractions of the figure's width."""
    width = (WIDTH_IN - LEFT_IN - RIGHT_IN - GAP_IN * (count - 1)) / count
    return [((LEFT_IN + j * (width + GAP_IN)) / WIDTH_IN, width / WIDTH_IN) for j in range(count)]


def _grid(fig, renderer, top_in: float, rows: list[dict]) -> list[list]:
    """Rows of panels, top to bottom, below ``top_in`` inches (the legend), without a layout
    engine (which measures every tick label: 0.45 s of a summary): each row is {"height": inches,
    "columns": n, "titles": [...], "xlabels": [...], "ticks": whether its x tick labels show}; the
    titles and x labels are broken to their panel's width and the space around each row is what
    its texts take. Sets the figure's height; returns the axes, a list per row."""
    laid = []
    for row in rows:
        n = row.get("columns", 1)
        width_in = _columns(n)[0][1] * WIDTH_IN
        titles, xlabels = ([_fitted(renderer, t, width_in, LABEL_PT, fig.dpi) if t else None
                            for t in row.get(name, [None] * n)] for name in ("titles", "xlabels"))
        above = max(_text_in(t, LABEL_PT) for t in titles) + PAD_IN
        below = (TICKS_IN if row.get("ticks", True) else 0.0) + max(_text_in(t, LABEL_PT) for t in xlabels) + PAD_IN
        laid.append((n, titles, xlabels, above, below))
    height = top_in + sum(row["height"] + above + below for row, (_, _, _, above, below) in zip(rows, laid))
    fig.set_size_inches(WIDTH_IN, height)
    y, axes = height - top_in, []
    for row, (n, titles, xlabels, above, below) in zip(rows, laid):
        y -= above + row["height"]
        panels = []
        for (left, width), title, xlabel in zip(_columns(n), titles, xlabels):
            ax = fig.add_axes([left, y / height, width, row["height"] / height])
            ax.tick_params(which="both", labelsize=FONT_PT, length=2.5, pad=1.5, labelbottom=row.get("ticks", True))
            ax.set_yticks([0.0, 0.5, 1.0])  # every panel shows fractions: three short labels leave room for the y label
            ax.set_yticks([0.25, 0.75], minor=True)
            ax.grid(alpha=0.3, lw=0.5)
            ax.grid(alpha=0.3, lw=0.5, which="minor", axis="y")
            if title:
                ax.set_title(title, fontsize=LABEL_PT, pad=3)
            if xlabel:
                ax.set_xlabel(xlabel, fontsize=LABEL_PT, labelpad=1.5)
            panels.append(ax)
        y -= below
        axes.append(panels)
    return axes


def _ecdf(ax, values: np.ndarray, count: int, color, log=False):
    """The ECDF of ``values`` over ``count`` runs (those without a value, such as a run that never
    got there, keep it below 1), with its pointwise 95 % Wilson band."""
    x = np.sort(values[values > 0] if log else values)
    if x.size == 0:
        return
    k = np.arange(1, x.size + 1)
    band = np.array([stats.wilson(int(j), count) for j in k])
    ax.fill_between(x, band[:, 0], band[:, 1], step="post", color=color, alpha=0.18, lw=0)
    ax.step(x, k / count, where="post", color=color, lw=1.0)


def plot_summary(df, spec: StudySpec, path: str | Path | None = None, by: str | None = None):
    """summary.png, drawn WIDTH_IN wide (one column of a paper) with text of FONT_PT and more.
    Per case (``by`` None): the ECDFs of t_nu_1pct and of z_final, a colour per case, and the
    completed and converged fractions; ``by`` (a varied key, factor()): a row of ECDFs per case,
    a colour per value or quartile of the key, and the converged fraction per case and value. The
    ECDFs carry their pointwise 95 % Wilson bands, the fractions their Wilson intervals."""
    from ..plots import FIGURE_LOCK

    groups = factor(spec, df, by) if by is not None and not df.empty else None
    with FIGURE_LOCK:  # the one lock of every figure: matplotlib is not thread-safe
        return _plot_summary(df, spec, path, by, groups)


CONVERGED_LABEL = "converged: nu_final <= simulation.converged_tolerance nu0"


def _plot_summary(df, spec: StudySpec, path, by, groups):
    from ..plots import finish_figure, new_figure

    fig = new_figure(path, figsize=(WIDTH_IN, 6.0), dpi=DPI)
    renderer = _renderer(fig)
    duration = float(spec.config(0).scenario.duration)
    df = never_is_duration(df, math.inf) if not df.empty else df  # never: no step (the ECDF stays below 1)
    done = df["scenario"].nunique() if not df.empty else 0
    header = f"{done} of {spec.total} scenarios" + (f", by {by}" if by else "")
    if groups is None:
        _by_case(fig, renderer, df, spec, duration, header)
    else:
        _by_factor(fig, renderer, df, spec, duration, header, groups)
    return finish_figure(fig, path, dpi=DPI)


def _by_case(fig, renderer, df, spec, duration, header):
    from matplotlib.patches import Patch

    handles = [Patch(color=CASE_COLORS[c]) for c in spec.cases]
    labels = [f"{c}: {CASE_NAMES[c]}" for c in spec.cases]
    handles += [Patch(facecolor="white", edgecolor="black"), Patch(facecolor="white", edgecolor="black", hatch="///")]
    labels += ["completed", "converged (hatched)"]
    top = _legend(fig, renderer, handles, labels, title=header) + PAD_IN
    (t_ax,), (z_ax,), (rate_ax,) = _grid(fig, renderer, top, [
        {"height": 1.35, "titles": ["(a) time to 1 % of nu0 (ECDF)"], "xlabels": ["t_nu_1pct (s)"]},
        {"height": 1.35, "titles": ["(b) final depth error (ECDF)"], "xlabels": ["final |z| (1/m)"]},
        {"height": 1.2, "titles": ["(c) completed and converged, 95 % intervals"], "xlabels": [CONVERGED_LABEL]}])
    for case in spec.cases:
        g = df[df["case"] == case] if not df.empty else df
        if g.empty:
            continue
        color = CASE_COLORS[case]
        _ecdf(t_ax, stats.finite(g["t_nu_1pct"]), len(g), color)
        z = stats.finite(g["z_final"])
        _ecdf(z_ax, z, z.size, color, log=True)  # case 4 uses the truth: z = 0, nothing on a log axis
        for offset, key, hatch in ((-0.2, None, None), (0.2, "converged", "///")):
            k = int((g["status"] == "completed").sum()) if key is None else int(g[key].sum())
            low, high = stats.wilson(k, len(g))
            p = k / len(g)
            rate_ax.bar(case + offset, p, width=0.38, color=color, edgecolor="black", lw=0.5, hatch=hatch,
                        alpha=0.6 if hatch else 1.0)
            rate_ax.errorbar(case + offset, p, yerr=[[p - low], [high - p]], fmt="none", ecolor="0.25",
                             elinewidth=0.8, capsize=1.5)
    t_ax.set(xlim=(0, duration), ylim=(0, 1.02))
    t_ax.set_ylabel("fraction of runs", fontsize=LABEL_PT)
    _log_decades(z_ax)
    z_ax.set_ylim(0, 1.02)
    z_ax.set_ylabel("fraction of runs", fontsize=LABEL_PT)
    rate_ax.set(xticks=list(spec.cases), xticklabels=[f"{c}: {CASE_NAMES[c]}" for c in spec.cases], ylim=(0, 1.05),
                xlim=(min(spec.cases) - 0.6, max(spec.cases) + 0.6))
    rate_ax.set_ylabel("fraction", fontsize=LABEL_PT)
    rate_ax.grid(False)


def _log_decades(ax, sharing=None) -> None:
    """A log x axis from the decade below its smallest value to the decade above its largest, so that
    at least two decades are labelled, and only decades (the minor ticks' labels, 3x10^-5 and the
    like, overlap on a narrow panel); left linear when nothing is drawn (a log axis without data warns)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    lines = [line for a in (sharing or [ax]) for line in a.get_lines()]
    x = np.concatenate([np.asarray(line.get_xdata(), float) for line in lines]) if lines else np.empty(0)
    x = x[np.isfinite(x) & (x > 0)]
    if x.size == 0:
        return
    ax.set_xscale("log")
    ax.set_xlim(10.0 ** np.floor(np.log10(x.min())), 10.0 ** np.ceil(np.log10(x.max()) + 1e-9))
    ax.xaxis.set_major_formatter(FuncFormatter(_decade))
    ax.xaxis.set_minor_formatter(NullFormatter())


SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _decade(value: float, _position=None) -> str:
    """A decade's tick label, 10⁻⁴, in plain text: matplotlib's $10^{-4}$ goes through its
    mathtext parser, 0.15 s of a summary."""
    if value <= 0 or not math.isclose(value, 10.0 ** round(math.log10(value))):
        return ""
    return "10" + str(round(math.log10(value))).translate(SUPERSCRIPTS)


def _group_colors(count: int, ordered: bool) -> list:
    from matplotlib import colormaps

    if ordered:  # values in order, quartiles: a sequential map (its light end left out: unreadable on white)
        return [colormaps["viridis"](x) for x in np.linspace(0.0, 0.85, count)]
    return [colormaps["tab10"](j) for j in range(count)]


def _by_factor(fig, renderer, df, spec, duration, header, groups):
    from matplotlib.lines import Line2D

    names, group, ordered = groups
    present = [j for j in range(len(names)) if np.any(group == j)]
    colors = dict(zip(range(len(names)), _group_colors(len(names), ordered)))
    handles = [Line2D([], [], color=colors[j], lw=1.5) for j in present]
    top = _legend(fig, renderer, handles, [names[j] for j in present], title=header) + PAD_IN
    last = len(spec.cases) - 1
    rows = [{"height": 1.0, "columns": 2, "ticks": k == last,
             "titles": ["t_nu_1pct (ECDF)", "final |z| (ECDF)"] if k == 0 else [None, None],
             "xlabels": ["t_nu_1pct (s)", "final |z| (1/m)"] if k == last else [None, None]}
            for k in range(len(spec.cases))]
    rows.append({"height": 1.15, "titles": ["converged per case and value, 95 % intervals"],
                 "xlabels": [CONVERGED_LABEL]})
    *panels, (rate_ax,) = _grid(fig, renderer, top, rows)
    cases = df["case"].to_numpy()
    for k, (case, (t_ax, z_ax)) in enumerate(zip(spec.cases, panels)):
        if k:
            t_ax.sharex(panels[0][0])
            z_ax.sharex(panels[0][1])
        z_ax.sharey(t_ax)
        for j in present:
            rows_j = df[(cases == case) & (group == j)]
            if rows_j.empty:
                continue
            _ecdf(t_ax, stats.finite(rows_j["t_nu_1pct"]), len(rows_j), colors[j])
            z = stats.finite(rows_j["z_final"])
            _ecdf(z_ax, z, z.size, colors[j], log=True)
        t_ax.set(xlim=(0, duration), ylim=(0, 1.02))
        t_ax.set_ylabel(f"{case}: {CASE_NAMES[case]}\nfraction", fontsize=LABEL_PT)
        z_ax.tick_params(labelleft=False)
        if not z_ax.has_data():
            z_ax.text(0.5, 0.5, "z = 0 (the truth)" if case == 4 else "no final depth error", ha="center",
                      va="center", fontsize=FONT_PT, transform=z_ax.transAxes)
    _log_decades(panels[0][1], [z_ax for _, z_ax in panels])  # shared: one log axis for the column
    step = 0.8 / max(1, len(present))
    for k, case in enumerate(spec.cases):
        for n, j in enumerate(present):
            flags = df.loc[(cases == case) & (group == j), "converged"].to_numpy(bool)
            if flags.size == 0:
                continue
            p, (low, high) = flags.mean(), stats.wilson(int(flags.sum()), flags.size)
            rate_ax.errorbar(k + (n - (len(present) - 1) / 2) * step, p, yerr=[[p - low], [high - p]], fmt="o",
                             color=colors[j], ms=3, elinewidth=0.8, capsize=1.5)
    rate_ax.set(xticks=range(len(spec.cases)), xticklabels=[f"{c}: {CASE_NAMES[c]}" for c in spec.cases],
                ylim=(-0.03, 1.05), xlim=(-0.6, len(spec.cases) - 0.4))
    rate_ax.set_ylabel("fraction converged", fontsize=LABEL_PT)
