"""A study's summary: summary.json, the console's table, the claims over a study, summary.png per
case or per value of a varied key, and report.html.

Every fraction comes with its Wilson 95 % interval and every median and percentile with its
percentile-bootstrap 95 % interval (visp_active.stats). Each bootstrap has a seed of its own, fixed
by what it describes (``_seed``), so the same records give the same summary.json byte for byte.

>>> doc = write_summary(Path("DIR"), claims=True, by="observer.alpha", formats=("png", "pdf"))
"""
from __future__ import annotations

import json
import math
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from . import _io, report, stats
from .config import ConfigError
from .results import CASE_COLORS, CASE_NAMES
from .study import METRICS, STRICT, STRICT_TOLERANCE, StudySpec, _chooser, _failed, _json_safe, _load_records, \
    _short, results_frame
from .sweep import CLAIM_CASES, CLAIMS, claims_of

__all__ = ["FIGURE_FORMATS", "PAIRED", "outcome_table", "plot_summary", "study_claims", "summarize",
           "write_summary"]

TIMES = ("t_nu_1pct", "t_z_10pct")  # a run that never gets there counts as the duration
# the paired per-scenario ratios of the claims: name -> (metric, case a, case b), a / b
PAIRED = {"t_nu_1pct_1_over_4": ("t_nu_1pct", 1, 4), "z_final_2_over_1": ("z_final", 2, 1)}
FIGURE_FORMATS = ("png", "pdf", "svg")
LISTED = 20  # scenarios that fail a claim, listed in the console (all of them in summary.json and report.html)


def _seed(*parts: Any) -> int:
    """The bootstrap seed of one figure, from what it describes ("1", "t_nu_1pct"): fixed, and
    different for each figure so that their resamples are independent."""
    return zlib.crc32("/".join(map(str, parts)).encode())


def _wilson(successes: int, trials: int) -> list[float] | None:
    interval = stats.wilson(int(successes), int(trials))
    return None if interval is None else list(interval)


def _finite(values) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    return x[np.isfinite(x)]


def _never_is_duration(frame, duration: float):
    """The table with its times of runs that never got there set to the duration (as the medians count them)."""
    return frame.assign(**{k: frame[k].fillna(duration) for k in TIMES if k in frame})


def summarize(spec: StudySpec, records: dict[int, dict], frame=None, claims: dict | None = None) -> dict:
    """summary.json: per case the count, the outcomes by status, the converged fraction (the
    records' "converged": nu_final <= simulation.converged_tolerance nu0) and the fraction that
    reached 1e-4 nu0 ("reached_1e-4"), each with its Wilson interval ("..._ci"); median / p5 / p95
    of t_nu_1pct and t_z_10pct (a run that never gets there counts as the duration) and of the final
    errors, each with its bootstrap interval; the paired per-scenario ratios of PAIRED whose cases
    ran (stats.paired: medians, intervals, counts, the sign test); for each varied key its effect:
    the Spearman rank correlation for numbers (per component for vectors), the medians per value
    (with their intervals) for a choice or a grid; ``claims`` (study_claims) when given.
    ``frame``: results_frame(spec, records), when the caller has it."""
    df = results_frame(spec, records) if frame is None else frame
    duration = float(spec.config(0).scenario.duration)
    doc = {"spec_hash": spec.hash(), "scenarios": spec.total, "done": len(records),
           "converged_means": "nu_final <= simulation.converged_tolerance nu0 (each record's 'converged'); "
                              f"{STRICT}: nu_final <= {STRICT_TOLERANCE:g} nu0",
           "intervals": {"confidence": stats.CONFIDENCE, "fractions": "Wilson score interval",
                         "quantiles": f"percentile bootstrap, {stats.RESAMPLES} resamples, a fixed seed for each"},
           "failed": sum(_failed(r) for r in records.values()), "duration": duration, "cases": {}, "paired": {},
           "effects": {}}
    if claims is not None:
        doc["claims"] = claims
    if df.empty:
        return _json_safe(doc)
    df = _never_is_duration(df, duration)
    for case, g in df.groupby("case"):
        n = len(g)
        statuses = {k: int(v) for k, v in g["status"].value_counts().items()}
        entry = {"name": CASE_NAMES[case], "count": n, "status": statuses,
                 "status_ci": {k: _wilson(v, n) for k, v in statuses.items()}}
        for flag in ("converged", STRICT):
            k = int(g[flag].sum())
            entry[flag], entry[f"{flag}_ci"] = k / n, _wilson(k, n)
        for metric in METRICS:
            entry[metric] = stats.describe(_finite(g[metric]), seed=_seed(case, metric))
        doc["cases"][str(case)] = entry
    by_case = {case: g.set_index("scenario") for case, g in df.groupby("case")}
    for name, (metric, a, b) in PAIRED.items():
        if a in by_case and b in by_case:
            x, y = by_case[a][metric].align(by_case[b][metric], join="inner")
            doc["paired"][name] = {"what": f"per scenario, case {a}'s {metric} over case {b}'s"
                                           + (" (never = the duration)" if metric in TIMES else ""),
                                   **stats.paired(x.to_numpy(float), y.to_numpy(float), seed=_seed(name))}
    for key, dist in sorted(spec.vary.items()):
        doc["effects"][key] = _effects(df, records, key, dist)
    return _json_safe(doc)


def _effects(df, records: dict[int, dict], key: str, dist: dict) -> dict:
    """Per case: a number's Spearman rank correlation with each metric (per component of a vector),
    or a choice's or a grid's median of each metric per value, with its bootstrap interval."""
    columns = [c for c in df.columns if c == key or c.startswith(key + "[")]
    effects = {}
    if "low" not in dist:  # which value each scenario had, from its record (scalars, vectors, points alike)
        choose = _chooser(dist)
        choice = {i: choose(r["parameters"].get(key)) for i, r in records.items()}
        values = dist.get("values") or dist.get("grid")
    for case, g in df.groupby("case"):
        if "low" in dist:
            effects[str(case)] = {col: {m: _spearman(g[col], g[m]) for m in METRICS} for col in columns}
            continue
        present = dict(iter(g.groupby(g["scenario"].map(choice))))  # one pass; a list may have 20 000 values
        per_value = {}
        for j, value in enumerate(values):
            entry = dict.fromkeys(m + suffix for m in METRICS for suffix in ("", "_ci"))
            for m in METRICS if j in present else ():
                x = _finite(present[j][m])
                if x.size:
                    entry[m] = float(np.median(x))
                    entry[f"{m}_ci"] = list(stats.quantile_interval(x, 50.0, seed=_seed(case, key, j, m)))
            per_value[json.dumps(value)] = entry
        effects[str(case)] = per_value
    return effects


def _spearman(a, b) -> float | None:
    """Spearman's rank correlation of the pairs where both are numbers (None below 3 pairs or for a
    constant): the Pearson correlation of their average ranks, in numpy (pandas' rank and corr
    took 0.15 s of a 4000-row summary)."""
    a, b = a.to_numpy(float), b.to_numpy(float)
    ok = np.isfinite(a) & np.isfinite(b)
    ranks = [_average_ranks(x[ok]) for x in (a, b)]
    if ok.sum() < 3 or any(np.ptp(r) == 0 for r in ranks):
        return None
    return float(np.corrcoef(*ranks)[0, 1])


def _average_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``x``, ties given the average of theirs."""
    _, inverse, counts = np.unique(x, return_inverse=True, return_counts=True)
    ends = np.cumsum(counts)  # the distinct values' last ranks, in order
    return (ends - (counts - 1) / 2.0)[inverse]


# --- the claims over a study ----------------------------------------------------------------------
def study_claims(spec: StudySpec, records: dict[int, dict]) -> dict:
    """Each claim of visp_active.sweep.CLAIMS over the scenarios done, from each record's metrics
    by sweep.claims_of (the sweep's definition): how many scenarios it can be told for
    ("evaluable"), how many meet it, the fraction with its Wilson interval, the scenarios that do
    not ("not_met", every one of them), how many it cannot be told for ("not_evaluable") and why
    ("why_not"): a case it needs that the study did not run, or, for "monotone", records written
    before the metrics had nu_monotone_after_norm."""
    verdicts = {i: claims_of(r["cases"]) for i, r in sorted(records.items())}
    doc = {}
    for key, text in CLAIMS.items():
        missing = [c for c in CLAIM_CASES[key] if c not in spec.cases]
        told = {i: v[key] for i, v in verdicts.items() if v[key] is not None}
        met = sum(told.values())
        entry = {"claim": text, "cases": list(CLAIM_CASES[key]), "evaluable": len(told), "met": met,
                 "fraction": met / len(told) if told else None, "fraction_ci": _wilson(met, len(told)),
                 "not_met": [i for i, ok in told.items() if not ok], "not_evaluable": len(verdicts) - len(told),
                 "why_not": None}
        if missing:
            entry["why_not"] = (f"needs case{'s' if len(missing) > 1 else ''} {', '.join(map(str, missing))}, which "
                                f"this study did not run")
        elif len(told) < len(verdicts):
            entry["why_not"] = ("records without nu_monotone_after_norm, which visp-active writes since issue 18: run "
                                "the batch again into another folder")
        doc[key] = entry
    return doc


# --- the console's and the report's table ---------------------------------------------------------
def _fraction(p: float | None, ci) -> str:
    if p is None:
        return "-"
    return f"{100 * p:.1f}% [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def _estimate(x: float | None, ci) -> str:
    """x [low, high]: x to 3 significant digits and its interval to the same decimals; a small or
    large x with its power of ten written once ("1.17 [0.89, 1.63]e-04")."""
    if x is None:
        return "-"
    if x == 0:
        return f"0 [{ci[0]:.3g}, {ci[1]:.3g}]"
    e = math.floor(math.log10(abs(x)))
    scaled = not 1e-2 <= abs(x) < 1e3
    scale = 10.0 ** e if scaled else 1.0
    decimals = max(0, 2 - math.floor(math.log10(abs(x) / scale)))
    low, mid, high = (f"{v / scale:.{decimals}f}" for v in (ci[0], x, ci[1]))
    return f"{mid} [{low}, {high}]" + (f"e{e:+03d}" if scaled else "")


OUTCOME_ROWS = (("completed", None), ("converged", "converged"), ("reached 1e-4", STRICT),
                ("t_nu_1pct (s)", "t_nu_1pct"), ("t_z_10pct (s)", "t_z_10pct"), ("nu_final / nu0", "nu_final_rel"),
                ("z_final (1/m)", "z_final"))


def _status_fraction(case: dict, status: str) -> str:
    count = case["status"].get(status, 0)
    return _fraction(count / case["count"], _wilson(count, case["count"]))


def outcome_table(doc: dict) -> tuple[list[str], list[list[str]]]:
    """summary.json's per-case figures as a table, a column per case: fractions [Wilson interval],
    medians [bootstrap interval]; the console and report.html print it."""
    cases = doc["cases"]
    header = ["", *(f"{k} {c['name']}" for k, c in cases.items())]
    rows = [["runs", *(str(c["count"]) for c in cases.values())]]
    # every other outcome a run had, then completed: a robot study's unreachable poses counted as any other
    ended = sorted({s for c in cases.values() for s in c["status"]} - {"completed"})
    rows += [[status, *(_status_fraction(c, status) for c in cases.values())] for status in ended]
    for label, key in OUTCOME_ROWS:
        row = [label]
        for c in cases.values():
            if key is None:
                row.append(_status_fraction(c, label))
            elif key in METRICS:
                row.append(_estimate(c[key]["median"], c[key]["median_ci"]))
            else:
                row.append(_fraction(c[key], c[f"{key}_ci"]))
        rows.append(row)
    return header, rows


def paired_lines(doc: dict) -> list[str]:
    """One line per paired ratio of summary.json: its median [interval], the pairs and the sign test."""
    lines = []
    for name, p in doc["paired"].items():
        r = p["ratio"]
        sign = "" if p["sign_test_p"] is None else f"; sign test p = {p['sign_test_p']:.2g}"
        lines.append(f"{p['what']}: median {_estimate(r['median'], r['median_ci'])} over {r['n']} scenarios, "
                     f"below 1 in {p['below']}, above in {p['above']}{sign}")
    return lines


def claim_lines(claims: dict, listed: int = LISTED) -> list[str]:
    """One line per claim: the fraction of scenarios meeting it [Wilson interval] and the first
    ``listed`` of those that do not, or why it cannot be told."""
    width = max(map(len, claims))
    lines = []
    for key, c in claims.items():
        if not c["evaluable"]:
            lines.append(f"{key:<{width}}  not evaluable: {c['why_not']}")
            continue
        text = f"{key:<{width}}  {_fraction(c['fraction'], c['fraction_ci'])} of {c['evaluable']}"
        failing = c["not_met"]
        if failing:
            more = f" and {len(failing) - listed} more (all in summary.json)" if len(failing) > listed else ""
            text += f"; not met: {', '.join(map(str, failing[:listed]))}{more}"
        if c["not_evaluable"]:
            text += f"; not evaluable for {c['not_evaluable']} other scenarios: {c['why_not']}"
        lines.append(text)
    return lines


def aligned(header: list[str], rows: list[list[str]]) -> list[str]:
    """A table's lines, its first column left-aligned and the others right-aligned."""
    widths = [max(len(r[j]) for r in [header, *rows]) for j in range(len(header))]
    return ["  ".join(v.ljust(w) if j == 0 else v.rjust(w) for j, (v, w) in enumerate(zip(r, widths))).rstrip()
            for r in [header, *rows]]


# --- the figure -----------------------------------------------------------------------------------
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
        raise ConfigError(f"--by {_short(by)}: not a varied key of {what} (varied: "
                          f"{', '.join(sorted(spec.vary)) or 'none'})")
    if rest and (not rest.endswith("]") or not rest[:-1].isdigit()):
        raise ConfigError(f"--by {_short(by)}: expected KEY, or KEY[i] for a vector's component i")
    if "low" not in dist:
        if rest:
            raise ConfigError(f"--by {_short(by)}: '{key}' is a choice or a grid; give it whole")
        values = dist.get("values") or dist.get("grid")
        if len(values) > MAX_GROUPS:
            raise ConfigError(f"--by {_short(by)}: {len(values)} values, more than the {MAX_GROUPS} colours one can "
                              f"tell apart")
        choose = _chooser(dist)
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
        raise ConfigError(f"--by {_short(by)}: '{key}' is a vector of {size}; give one component, {key}[0] to "
                          f"{key}[{size - 1}]" if size else f"--by {_short(by)}: '{key}' is a number; give it whole")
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
    from .plots import FIGURE_LOCK

    groups = factor(spec, df, by) if by is not None and not df.empty else None
    with FIGURE_LOCK:  # the one lock of every figure: matplotlib is not thread-safe
        return _plot_summary(df, spec, path, by, groups)


CONVERGED_LABEL = "converged: nu_final <= simulation.converged_tolerance nu0"


def _plot_summary(df, spec: StudySpec, path, by, groups):
    from .plots import _finish, _new_figure

    fig = _new_figure(path, figsize=(WIDTH_IN, 6.0), dpi=DPI)
    renderer = _renderer(fig)
    duration = float(spec.config(0).scenario.duration)
    df = _never_is_duration(df, math.inf) if not df.empty else df  # never: no step (the ECDF stays below 1)
    done = df["scenario"].nunique() if not df.empty else 0
    header = f"{done} of {spec.total} scenarios" + (f", by {by}" if by else "")
    if groups is None:
        _by_case(fig, renderer, df, spec, duration, header)
    else:
        _by_factor(fig, renderer, df, spec, duration, header, groups)
    return _finish(fig, path, dpi=DPI)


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
        _ecdf(t_ax, _finite(g["t_nu_1pct"]), len(g), color)
        z = _finite(g["z_final"])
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
            _ecdf(t_ax, _finite(rows_j["t_nu_1pct"]), len(rows_j), colors[j])
            z = _finite(rows_j["z_final"])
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


# --- the files --------------------------------------------------------------------------------------
def write_summary(out: Path, spec: StudySpec | None = None, records: dict[int, dict] | None = None,
                  claims: bool = False, by: str | None = None, formats: tuple[str, ...] = ("png",)) -> dict:
    """runs.parquet, summary.json, summary.png (and summary.pdf, .svg of ``formats``) and report.html
    in ``out``, from its runs.jsonl (a partial batch works); with ``claims``, the claims over the
    study in summary.json and the report; ``by``: the figure per value of that varied key (factor()).
    A wrong ``by`` or format is refused (ConfigError) before anything is written."""
    if spec is None or records is None:
        spec, records = _load_records(out)
    unknown = [f for f in formats if f not in FIGURE_FORMATS]
    if unknown:
        raise ConfigError(f"--figure-format {unknown[0]}: expected some of {', '.join(FIGURE_FORMATS)}")
    df = results_frame(spec, records)
    if by is not None and not df.empty:
        factor(spec, df, by)  # checked now: nothing is written for a key the study does not vary
    with _io.atomic_path(out / "runs.parquet") as tmp:
        df.to_parquet(tmp, index=False)
    doc = summarize(spec, records, df, study_claims(spec, records) if claims else None)
    _io.write_text(out / "summary.json", json.dumps(doc, indent=1) + "\n")
    fig = plot_summary(df, spec, out / "summary.png", by=by)
    for extra in dict.fromkeys(formats):
        if extra != "png":
            from .plots import FIGURE_LOCK, _finish

            with FIGURE_LOCK:
                _finish(fig, out / f"summary.{extra}", dpi=DPI)
    report.write(out / "report.html", report_page(out, spec, records, doc, (out / "summary.png").read_bytes(), by))
    return doc


def report_page(out: Path, spec: StudySpec, records: dict[int, dict], doc: dict, png: bytes,
                by: str | None = None) -> str:
    """report.html: the outcome table with its intervals, the paired ratios, the claims (when the
    summary has them), the figure, each failed scenario's index, case, status and message, and the
    spec; one self-contained page (report.py)."""
    sections = []
    if doc["cases"]:
        header, rows = outcome_table(doc)
        sections.append(report.section(
            "Outcomes", report.table(rows, header),
            report.paragraph("Fractions with their 95 % Wilson score intervals; medians with their 95 % percentile-"
                             f"bootstrap intervals ({stats.RESAMPLES} resamples, fixed seeds); a run that never "
                             f"gets there counts as the duration ({doc['duration']:g} s). {doc['converged_means']}.",
                             note=True)))
    else:
        sections.append(report.section("Outcomes", report.paragraph("No scenario is done yet.")))
    if doc["paired"]:
        rows = [[p["what"], _estimate(p["ratio"]["median"], p["ratio"]["median_ci"]), p["ratio"]["n"], p["below"],
                 p["above"], p["equal"], "-" if p["sign_test_p"] is None else f"{p['sign_test_p']:.2g}"]
                for p in doc["paired"].values()]
        sections.append(report.section("Paired ratios", report.table(
            rows, ["ratio", "median [95 %]", "scenarios", "below 1", "above 1", "equal", "sign test p"])))
    if "claims" in doc:
        rows = []
        for key, c in doc["claims"].items():
            fraction = _fraction(c["fraction"], c["fraction_ci"]) if c["evaluable"] else "not evaluable"
            rows.append([key, c["claim"], fraction, c["evaluable"], ", ".join(map(str, c["not_met"])) or "none",
                         f"{c['not_evaluable']}: {c['why_not']}" if c["not_evaluable"] or c["why_not"] else ""])
        sections.append(report.section("Claims", report.table(
            rows, ["claim", "what", "met [95 %]", "evaluable", "scenarios not meeting it", "not evaluable"])))
    alt = f"ECDFs of t_nu_1pct and z_final and the converged fractions, {'by ' + by if by else 'per case'}"
    sections.append(report.section("Figure", report.figure(png, alt)))
    failed = [[i, int(case), m["status"], m["message"]] for i, r in sorted(records.items())
              for case, m in sorted(r["cases"].items()) if m["status"] != "completed"]
    sections.append(report.section(
        f"Failed scenarios ({doc['failed']})",
        report.table(failed, ["scenario", "case", "status", "message"]) if failed
        else report.paragraph("Every case of every scenario done completed.")))
    sections.append(report.section("Spec", report.paragraph(f"{spec.source}, hash {spec.hash()}", note=True),
                                   report.preformatted(spec.canonical())))
    return report.page(f"Study {out.name}: {doc['done']} of {doc['scenarios']} scenarios", sections)

