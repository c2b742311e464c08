"""Two studies over the same scenario draws compared scenario by scenario: an ablation.

Study B is study A's spec with one or more run settings changed ([base], or study.early_stop):
the same seed, [vary], number of scenarios and mode, so that scenario i of each ran from the same
draw. Each metric is paired per scenario and case, B against A: the ratio B / A, the difference
B - A, how many scenarios B has lower, higher or equal, and the sign test (visp_active.stats).

>>> comparison = Comparison.from_folders("study-kd4", "study-kd3")
>>> comparison.table        # one row per matched scenario and case: both sides, differences, ratios
>>> comparison.summary      # the compare.json document
>>> comparison.write("kd4-vs-kd3")   # compare.json, compare.parquet, compare.png, report.html
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import _io
from ..config import ConfigError, config_items, short
from ..results import CASE_COLORS, CASE_NAMES
from ..studies.journal import StudyRecords, load_records
from ..studies.spec import StudySpec
from ..studies.table import STRICT, results_frame
from . import report, stats
from .text import estimate_text, fraction_text

__all__ = ["Comparison", "check_comparable", "run_settings"]

# times to a threshold: a run that never gets there counts as its study's duration (summarize's rule)
TIMES = ("t_nu_1pct", "t_z_10pct", "t_z_20pct")
# every metric compared, when it is a number in both studies; lower is better for the times and errors
COMPARED = {
    "t_nu_1pct": "s to nu <= 1 % nu0", "t_z_10pct": "s to |z| <= 10 % z0", "t_z_20pct": "s to |z| <= 20 % z0",
    "t_end": "s: when the run ended (settled, with early_stop)", "nu_final_rel": "nu_final / nu0",
    "z_final": "final |z| (1/m)", "z_3s": "|z| at 3 s (1/m)", "v_max": "largest |v| (m/s)",
    "w_max": "largest |w| (rad/s)",
}
SHOWN = ("t_nu_1pct", "z_final")  # compare.png's rows: the paper's two claims (time to converge, depth error)
HEADLINE = ("t_nu_1pct", "t_z_10pct", "nu_final_rel", "z_final")  # printed by the command; all in compare.json
# settings that cannot change a run's metrics: how the time series are kept
NOT_RUN_SETTINGS = {"simulation.record_every"}
FILES = ("compare.json", "compare.parquet", "compare.png", "report.html")


def run_settings(spec: StudySpec) -> dict[str, Any]:
    """Every setting a scenario of ``spec`` runs with that is the same for all of them: [base]
    over data/paper.toml's defaults, study.early_stop as simulation.early_stop; the varied keys
    and the recording left out."""
    config = spec.config(0)
    items = config_items(config.scenario, config.image if spec.mode == "image" else None)
    return {k: v for k, v in items.items() if k not in spec.vary and k not in NOT_RUN_SETTINGS}


def check_comparable(a: StudySpec, b: StudySpec, names: tuple[str, str] = ("A", "B")) -> dict[str, dict]:
    """The settings that differ between two specs over the same draws ({key: {"a", "b"}}).
    ConfigError in one line naming what keeps them from being paired: the seed, the number of
    scenarios, the mode, a [vary] key, no case in common, or no run setting that differs."""
    def refuse(what: str, va: Any, vb: Any) -> None:
        raise ConfigError(f"{names[0]} and {names[1]}: not the same scenario draws: {what} is {short(va)} in "
                          f"{names[0]} and {short(vb)} in {names[1]}; compare two studies of one spec with a [base] "
                          f"setting changed")

    for what, va, vb in (("study.seed", a.seed, b.seed), ("study.scenarios", a.scenarios, b.scenarios),
                         ("study.mode", a.mode, b.mode)):
        if va != vb:
            refuse(what, va, vb)
    for key in sorted(set(a.vary) | set(b.vary)):
        if a.vary.get(key) != b.vary.get(key):
            absent = "not varied"
            refuse(f"[vary] '{key}'", a.vary.get(key, absent), b.vary.get(key, absent))
    if not set(a.cases) & set(b.cases):
        raise ConfigError(f"{names[0]} and {names[1]}: no case in common (study.cases {list(a.cases)} and "
                          f"{list(b.cases)}); nothing to pair")
    sa, sb = run_settings(a), run_settings(b)
    differ = {k: {"a": sa.get(k), "b": sb.get(k)} for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)}
    if not differ:
        raise ConfigError(f"{names[0]} and {names[1]}: the same settings (spec hashes {a.hash()[:12]} and "
                          f"{b.hash()[:12]}; no [base] setting or study.early_stop differs): nothing to compare")
    return differ


class Comparison:
    """Study B against study A over the scenarios done in both, matched scenario by scenario and
    case by case (the cases of both). Built from two studies (``Study.compare``; anything with a
    ``spec`` and its ``records``, as StudyRecords) or two
    study folders (``from_folders``); ConfigError when they cannot be paired (check_comparable)
    or no scenario is done in both."""

    def __init__(self, a: StudyRecords, b: StudyRecords, names: tuple[str, str] = ("A", "B")):
        self.a, self.b, self.names = a, b, tuple(names)
        self.differences = check_comparable(a.spec, b.spec, self.names)
        self.matched = sorted(set(a.records) & set(b.records))
        if not self.matched:
            raise ConfigError(f"{names[0]} and {names[1]}: no scenario is done in both ({len(a.records)} and "
                              f"{len(b.records)} of {a.spec.total} done); run their batches first")
        self.cases = [c for c in a.spec.cases if c in b.spec.cases]
        self.table, self.metrics = self._table()  # metrics: those compared (numbers in both)
        self.summary = self._summary()

    @classmethod
    def from_folders(cls, a: str | Path, b: str | Path) -> "Comparison":
        """The studies of two study folders (partial batches work): ConfigError naming a folder
        that is not one, or what keeps them from being paired."""
        return cls(*(StudyRecords(*load_records(Path(folder))) for folder in (a, b)), names=(str(a), str(b)))

    def _side(self, study: StudyRecords):
        """One study's rows of the matched scenarios and common cases, the times never reached
        set to its duration (and marked in "<time>_reached")."""
        frame = results_frame(study.spec, {i: study.records[i] for i in self.matched})
        duration = float(study.spec.config(0).scenario.duration)
        for m in TIMES:
            if m in frame:
                frame[f"{m}_reached"] = frame[m].notna()
                frame[m] = frame[m].fillna(duration)
        return frame[frame["case"].isin(self.cases)].set_index(["scenario", "case"]).sort_index()

    def _table(self):
        """The table (one row per matched scenario and case) and the metrics it compares."""
        import pandas as pd

        fa, fb = self._side(self.a), self._side(self.b)
        varied = [c for c in fa.columns if any(c == k or c.startswith(k + "[") for k in self.a.spec.vary)]
        metrics = [m for m in COMPARED if m in fa and m in fb and fa[m].notna().any() and fb[m].notna().any()]
        columns = {c: fa[c] for c in varied}
        for side, frame in (("a", fa), ("b", fb)):
            columns[f"status_{side}"] = frame["status"]
            columns[f"converged_{side}"] = frame["converged"]
            columns[f"{STRICT}_{side}"] = frame[STRICT]
        for m in metrics:
            va, vb = fa[m].astype(float), fb[m].astype(float)
            columns.update({f"{m}_a": va, f"{m}_b": vb, f"{m}_diff": vb - va,
                            f"{m}_ratio": (vb / va).where(va > 0)})  # as stats.paired: B / A where A > 0
            if m in TIMES:
                columns.update({f"{m}_reached_a": fa[f"{m}_reached"], f"{m}_reached_b": fb[f"{m}_reached"]})
        return pd.DataFrame(columns, index=fa.index).reset_index(), metrics

    def _summary(self) -> dict:
        durations = {side: float(s.spec.config(0).scenario.duration) for side, s in (("a", self.a), ("b", self.b))}
        doc = {
            "a": {"folder": self.names[0], "spec_hash": self.a.spec.hash(), "done": len(self.a.records)},
            "b": {"folder": self.names[1], "spec_hash": self.b.spec.hash(), "done": len(self.b.records)},
            "scenarios": self.a.spec.total, "matched": len(self.matched), "cases": self.cases,
            "differences": self.differences,
            "means": {"ratio": "B / A per scenario (where A > 0)", "difference": "B - A per scenario",
                      "b_lower": "scenarios where B's value is below A's (better for a time or an error)",
                      "never_reached": f"a run that never reaches a time threshold ({', '.join(TIMES)}) counts as "
                                       f"its study's duration (A {durations['a']:g} s, B {durations['b']:g} s)",
                      "converged": "nu_final <= simulation.converged_tolerance nu0 (each record's 'converged')",
                      "sign_test_p": "two-sided exact sign test of B - A (for converged: McNemar's exact test)",
                      "intervals": f"{stats.CONFIDENCE:.0%}: Wilson for fractions, seeded bootstrap for quantiles"},
            "per_case": {},
        }
        for case in self.cases:
            g = self.table[self.table["case"] == case]
            ca, cb = g["converged_a"].to_numpy(bool), g["converged_b"].to_numpy(bool)
            converged = {"a": float(ca.mean()), "a_ci": list(stats.wilson(int(ca.sum()), ca.size)),
                         "b": float(cb.mean()), "b_ci": list(stats.wilson(int(cb.sum()), cb.size)),
                         "a_only": int(np.sum(ca & ~cb)), "b_only": int(np.sum(cb & ~ca)),
                         "both": int(np.sum(ca & cb)), "neither": int(np.sum(~ca & ~cb)),
                         "sign_test_p": stats.sign_test(cb.astype(float) - ca.astype(float))}
            metrics = {}
            for m in self.metrics:
                a, b = g[f"{m}_a"].to_numpy(float), g[f"{m}_b"].to_numpy(float)
                doc_m = stats.paired(b, a)
                doc_m["b_lower"], doc_m["b_higher"] = doc_m.pop("below"), doc_m.pop("above")
                if m in TIMES:
                    doc_m["never_reached"] = {side: int((~g[f"{m}_reached_{side}"]).sum()) for side in ("a", "b")}
                metrics[m] = doc_m
            doc["per_case"][str(case)] = {
                "name": CASE_NAMES[case], "pairs": int(len(g)), "converged": converged,
                "failed": {side: int(np.sum(g[f"status_{side}"] != "completed")) for side in ("a", "b")},
                "metrics": metrics}
        return _io.json_safe(doc)

    def groups(self, by: str | None) -> tuple[list[str], np.ndarray]:
        """The table's rows grouped by a varied key (summary.factor: one group per value of a
        choice or a grid, per quartile of a number or a vector's component "key[j]"): (labels,
        each row's label index); one group without ``by``. ConfigError naming the key when it is
        not varied."""
        if by is None:
            return ["all"], np.zeros(len(self.table), int)
        from .figures import factor

        labels, which, _ = factor(self.a.spec, self.table, by, "the studies")
        return labels, which

    def plot(self, path: str | Path | None = None, by: str | None = None):
        """compare.png, one column of a paper wide: per case (rows) the ECDF of the ratio B / A of
        t_nu_1pct and of z_final (columns) on a log axis with a line at 1 (left of it B is
        lower), one line per group of ``by`` (see groups); returns the Figure."""
        from ..plots import FIGURE_LOCK

        labels, which = self.groups(by)
        with FIGURE_LOCK:  # the one lock of every figure: matplotlib is not thread-safe
            return self._plot(path, by, labels, which)

    def _plot(self, path, by, labels, which):
        import matplotlib

        from ..plots import finish_figure, new_figure
        from .figures import DPI, FONT_PT, LABEL_PT, WIDTH_IN

        shown = [m for m in SHOWN if m in self.metrics]
        # drawn at the size a paper prints it, one column wide: a row per case, a column per metric
        legend_in = 0.0 if by is None else 0.45 + 0.14 * math.ceil(len(labels) / 2)
        fig = new_figure(path, figsize=(WIDTH_IN, 0.45 + 1.45 * len(self.cases) + legend_in), dpi=DPI,
                          layout="constrained")
        axes = fig.subplots(len(self.cases), max(1, len(shown)), squeeze=False)
        colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.85, len(labels)))
        sizes = np.bincount(which[self.table["case"].to_numpy() == self.cases[0]], minlength=len(labels))
        for row, case in enumerate(self.cases):
            for col, m in enumerate(shown):
                ax = axes[row][col]
                in_case = (self.table["case"] == case).to_numpy()
                drawn = []
                for j, label in enumerate(labels):
                    ratio = self.table.loc[in_case & (which == j), f"{m}_ratio"].dropna().to_numpy(float)
                    colour = CASE_COLORS[case] if by is None else colours[j]
                    drawn.append(_ecdf(ax, ratio, colour))
                ratios = np.concatenate(drawn)
                if ratios.size:  # a log axis with nothing on it warns
                    ax.axvline(1.0, color="grey", ls="--", lw=0.8)
                    _ratio_axis(ax, ratios)
                else:
                    ax.set_xticks([])
                    ax.text(0.5, 0.5, "no pair with A > 0", transform=ax.transAxes, ha="center", fontsize=FONT_PT)
                ax.set_ylim(0, 1.02)
                ax.tick_params(labelsize=FONT_PT, pad=1.5)
                if row == len(self.cases) - 1:
                    ax.set_xlabel(f"{m}: B / A", fontsize=LABEL_PT, labelpad=1.5)
                ax.set_title(f"{case}: {CASE_NAMES[case]}, {m}", fontsize=LABEL_PT, pad=2)
                ax.grid(alpha=0.3)
                if col == 0:
                    ax.set_ylabel("fraction", fontsize=LABEL_PT)
        if by is not None:  # below the panels, where it hides no line
            from matplotlib.lines import Line2D

            handles = [Line2D([], [], color=colours[j], label=f"{label}: {sizes[j]}")
                       for j, label in enumerate(labels)]
            fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=FONT_PT, title=f"{by} (scenarios)",
                       title_fontsize=FONT_PT, frameon=False)
        fig.suptitle(f"B / A per scenario, {len(self.matched)} of {self.a.spec.total} matched (left of 1: B lower)",
                     fontsize=LABEL_PT)
        return finish_figure(fig, path)

    def write(self, out: str | Path | _io.OutputSet, by: str | None = None, what: str = "out") -> dict[str, Path]:
        """compare.json, compare.parquet, compare.png and report.html in the folder ``out``,
        published whole (_io.OutputSet: new, empty, or an earlier comparison's; BadPath
        otherwise; an OutputSet the caller took). ``by`` is checked before anything is written."""
        self.groups(by)  # a wrong key refused before the folder is touched
        target = out if isinstance(out, _io.OutputSet) else _io.OutputSet(out, what, kind="compare")
        with target:
            tmp = target.tmp
            _io.write_text(tmp / "compare.json", json.dumps({**self.summary, "by": by}, indent=1) + "\n")
            with _io.atomic_path(tmp / "compare.parquet") as parquet:
                self.table.to_parquet(parquet, index=False)
            fig = self.plot(tmp / "compare.png", by)
            report.write(tmp / "report.html", self.report(fig))
            published = target.publish("compare")
        return {name: published / name for name in FILES}

    @property
    def identical(self) -> list[str]:
        """The cases where B = A in every pair, for every metric and the convergence (a setting the
        case does not read): the console and the report fold them into one line."""
        return [c for c, d in self.summary["per_case"].items()
                if d["pairs"] and all(doc["equal"] == doc["pairs"] for doc in d["metrics"].values())
                and d["converged"]["a_only"] == d["converged"]["b_only"] == 0]

    def identical_text(self) -> str:
        """The one line of the identical cases ("" when none)."""
        cases = self.identical
        if not cases:
            return ""
        d = self.summary["per_case"]
        names = ", ".join(f"{c} {d[c]['name']}" for c in cases)
        return (f"case{'s' if len(cases) > 1 else ''} {names}: B = A in every pair "
                f"({', '.join(str(d[c]['pairs']) for c in cases)} pairs), every metric and the convergence")

    def report(self, figure) -> str:
        """report.html's text: both specs and what differs, the matching, the converged
        fractions, the paired metrics with their intervals, and the figure (plot()'s Figure)."""
        s, names = self.summary, self.names
        studies = report.table(
            [[side.upper(), names[j], s[side]["spec_hash"][:16], s[side]["done"]] for j, side in enumerate("ab")],
            ["", "folder", "spec hash", "scenarios done"])
        differ = report.table([[k, _label(v["a"]), _label(v["b"])] for k, v in s["differences"].items()],
                              ["setting", "A", "B"])
        converged = report.table([[f"{c} {d['name']}", d["pairs"], converged_text(d["converged"], "a"),
                                   converged_text(d["converged"], "b"), d["converged"]["a_only"], d["converged"]["b_only"],
                                   p_text(d["converged"]["sign_test_p"])] for c, d in s["per_case"].items()],
                                 ["case", "pairs", "A converged", "B converged", "A only", "B only", "p"])
        rows, identical = [], self.identical
        for c, d in s["per_case"].items():
            if c in identical:
                continue
            for m, doc in d["metrics"].items():
                rows.append([f"{c} {d['name']}", m, doc["pairs"], interval_text(doc["ratio"]), interval_text(doc["difference"]),
                             doc["b_lower"], doc["b_higher"], doc["equal"], p_text(doc["sign_test_p"])])
        paired = report.table(rows, ["case", "metric", "pairs", "median B / A [95 %]", "median B - A [95 %]",
                                     "B lower", "B higher", "equal", "sign test p"])
        if identical:
            paired += report.paragraph(self.identical_text())
        means = "; ".join(f"{k}: {v}" for k, v in s["means"].items())
        return report.page(f"Comparison: {names[1]} against {names[0]}", [
            report.section("Studies", studies, report.paragraph(
                f"{s['matched']} of {s['scenarios']} scenarios done in both and matched, cases {s['cases']}.")),
            report.section("Settings that differ", differ),
            report.section("Converged", converged),
            report.section("Paired metrics", paired, report.paragraph(means, note=True),
                           report.paragraph("; ".join(f"{m}: {COMPARED[m]}" for m in self.metrics), note=True)),
            report.section("Figure", report.figure(figure, "ECDF of B / A per case")),
            report.section("Specs", report.paragraph("A"), report.preformatted(self.a.spec.canonical()),
                           report.paragraph("B"), report.preformatted(self.b.spec.canonical())),
        ])


def _ecdf(ax, values: np.ndarray, colour) -> np.ndarray:
    """Draws the ECDF of ``values`` at their positive ones (zeros, which a log axis cannot show,
    raise its start); returns the values drawn."""
    x = np.sort(values)
    zeros = int(np.sum(x <= 0))
    positive = x[zeros:]
    if positive.size:
        # from the fraction below the first value drawn, so that its step shows too
        ax.step(np.concatenate([positive[:1], positive]), np.arange(zeros, x.size + 1) / x.size, where="post",
                color=colour)
    return positive


def _ratio_axis(ax, ratios: np.ndarray) -> None:
    """A log axis of ratios, as far on each side of 1 (a ratio r and 1 / r equally far) as the
    middle 95 % of them (a few far ratios would squeeze the rest into a line; how many lie beyond
    is written on the panel), with ticks its width can label without overlap: linear steps
    within 0.7 of a decade (where matplotlib would label every minor tick), 1-2-5 within 2.5
    decades, decades beyond."""
    from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter

    low, high = np.quantile(ratios, [0.025, 0.975])
    reach = 1.08 * max(1.05, float(high), 1.0 / float(low))
    beyond = int(np.sum((ratios < 1.0 / reach) | (ratios > reach)))
    if beyond:
        ax.text(0.03, 0.97, f"{beyond} beyond the axis", transform=ax.transAxes, va="top", fontsize=7.0)
    elif np.all(ratios == 1.0):
        ax.text(0.03, 0.97, f"B = A in all {ratios.size}", transform=ax.transAxes, va="top", fontsize=7)
    ax.set_xscale("log")
    ax.set_xlim(1.0 / reach, reach)
    span = 2.0 * np.log10(reach)
    locator = MaxNLocator(4, steps=[1, 2, 5, 10]) if span < 0.7 else LogLocator(subs=(1.0, 2.0, 5.0)) if span < 2.5 else LogLocator()
    ax.xaxis.set_major_locator(locator)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _label(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def converged_text(doc: dict, side: str) -> str:
    """One side's converged fraction as summarize writes every fraction: 96.0% [92.3, 98.0]."""
    return fraction_text(doc[side], doc[f"{side}_ci"])


def interval_text(doc: dict) -> str:
    """A paired ratio's median [its interval] as every estimate is written (estimate_text), to 4
    significant digits: ratios near 1 differ in the third."""
    return estimate_text(doc["median"], doc["median_ci"], digits=4)


def p_text(p: float | None) -> str:
    """A p-value to 2 digits, "-" when there is none."""
    return "-" if p is None else f"{p:.2g}"
