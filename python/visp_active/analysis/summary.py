"""A study's summary: summary.json, the console's table, the claims over a study, summary.png per
case or per value of a varied key, and report.html.

Every fraction comes with its Wilson 95 % interval and every median and percentile with its
percentile-bootstrap 95 % interval (visp_active.stats). Each bootstrap has a seed of its own, fixed
by what it describes (``_seed``), so the same records give the same summary.json byte for byte.

>>> doc = write_summary(Path("DIR"), claims=True, by="observer.alpha", formats=("png", "pdf"))
"""
from __future__ import annotations

import json
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from .. import _io
from ..config import ConfigError
from ..results import CASE_NAMES
from ..studies.journal import failed, load_records
from ..studies.spec import StudySpec, chooser
from ..studies.table import METRICS, STRICT, STRICT_TOLERANCE, TIMES, never_is_duration, results_frame
from . import report, stats
from .claims import CLAIMS_FLOOR_NOTE, floor_text, study_claims, wilson_interval
from .figures import DPI, factor, plot_summary
from .text import estimate_text, fraction_text

__all__ = ["FIGURE_FORMATS", "PAIRED", "outcome_table", "paired_lines", "summarize", "write_summary"]

# the paired per-scenario ratios of the claims: name -> (metric, case a, case b), a / b
PAIRED = {"t_nu_1pct_1_over_4": ("t_nu_1pct", 1, 4), "z_final_2_over_1": ("z_final", 2, 1)}
FIGURE_FORMATS = ("png", "pdf", "svg")


def _seed(*parts: Any) -> int:
    """The bootstrap seed of one figure, from what it describes ("1", "t_nu_1pct"): fixed, and
    different for each figure so that their resamples are independent."""
    return zlib.crc32("/".join(map(str, parts)).encode())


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
           "failed": sum(failed(r) for r in records.values()), "duration": duration, "cases": {}, "paired": {},
           "effects": {}}
    if claims is not None:
        doc["claims"] = claims
    if df.empty:
        return _io.json_safe(doc)
    df = never_is_duration(df, duration)
    for case, g in df.groupby("case"):
        n = len(g)
        statuses = {k: int(v) for k, v in g["status"].value_counts().items()}
        entry = {"name": CASE_NAMES[case], "count": n, "status": statuses,
                 "status_ci": {k: wilson_interval(v, n) for k, v in statuses.items()}}
        for flag in ("converged", STRICT):
            k = int(g[flag].sum())
            entry[flag], entry[f"{flag}_ci"] = k / n, wilson_interval(k, n)
        for metric in METRICS:
            entry[metric] = stats.describe(stats.finite(g[metric]), seed=_seed(case, metric))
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
    return _io.json_safe(doc)


def _effects(df, records: dict[int, dict], key: str, dist: dict) -> dict:
    """Per case: a number's Spearman rank correlation with each metric (per component of a vector),
    or a choice's or a grid's median of each metric per value, with its bootstrap interval."""
    columns = [c for c in df.columns if c == key or c.startswith(key + "[")]
    effects = {}
    if "low" not in dist:  # which value each scenario had, from its record (scalars, vectors, points alike)
        choose = chooser(dist)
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
                x = stats.finite(present[j][m])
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


# --- the console's and the report's table ---------------------------------------------------------
OUTCOME_ROWS = (("completed", None), ("converged", "converged"), ("reached 1e-4", STRICT),
                ("t_nu_1pct (s)", "t_nu_1pct"), ("t_z_10pct (s)", "t_z_10pct"), ("nu_final / nu0", "nu_final_rel"),
                ("z_final (1/m)", "z_final"))


def _status_fraction(case: dict, status: str) -> str:
    count = case["status"].get(status, 0)
    return fraction_text(count / case["count"], wilson_interval(count, case["count"]))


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
                row.append(estimate_text(c[key]["median"], c[key]["median_ci"]))
            else:
                row.append(fraction_text(c[key], c[f"{key}_ci"]))
        rows.append(row)
    return header, rows


def paired_lines(doc: dict) -> list[str]:
    """One line per paired ratio of summary.json: its median [interval], the pairs and the sign test."""
    lines = []
    for name, p in doc["paired"].items():
        r = p["ratio"]
        sign = "" if p["sign_test_p"] is None else f"; sign test p = {p['sign_test_p']:.2g}"
        lines.append(f"{p['what']}: median {estimate_text(r['median'], r['median_ci'])} over {r['n']} scenarios, "
                     f"below 1 in {p['below']}, above in {p['above']}{sign}")
    return lines


# --- the files --------------------------------------------------------------------------------------
def write_summary(out: Path, spec: StudySpec | None = None, records: dict[int, dict] | None = None,
                  claims: bool = False, by: str | None = None, formats: tuple[str, ...] = ("png",)) -> dict:
    """runs.parquet, summary.json, summary.png (and summary.pdf, .svg of ``formats``) and report.html
    in ``out``, from its runs.jsonl (a partial batch works); with ``claims``, the claims over the
    study in summary.json and the report; ``by``: the figure per value of that varied key (factor()).
    A wrong ``by`` or format is refused (ConfigError) before anything is written."""
    if spec is None or records is None:
        spec, records = load_records(out)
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
            from ..plots import FIGURE_LOCK, finish_figure

            with FIGURE_LOCK:
                finish_figure(fig, out / f"summary.{extra}", dpi=DPI)
    for stale in sorted(set(FIGURE_FORMATS) - set(formats) - {"png"}):  # an earlier summary's: not of this one
        (out / f"summary.{stale}").unlink(missing_ok=True)
    report.write(out / "report.html", report_page(out, spec, records, doc, fig, by))
    return doc


def report_page(out: Path, spec: StudySpec, records: dict[int, dict], doc: dict, fig,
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
        rows = [[p["what"], estimate_text(p["ratio"]["median"], p["ratio"]["median_ci"]), p["ratio"]["n"], p["below"],
                 p["above"], p["equal"], "-" if p["sign_test_p"] is None else f"{p['sign_test_p']:.2g}"]
                for p in doc["paired"].values()]
        sections.append(report.section("Paired ratios", report.table(
            rows, ["ratio", "median [95 %]", "scenarios", "below 1", "above 1", "equal", "sign test p"])))
    if "claims" in doc:
        rows = []
        for key, c in doc["claims"].items():
            fraction = fraction_text(c["fraction"], c["fraction_ci"]) if c["evaluable"] else "not evaluable"
            rows.append([key, c["claim"], floor_text(c.get("nu_floor")) or "-", fraction, c["evaluable"],
                         ", ".join(map(str, c["not_met"])) or "none",
                         f"{c['not_evaluable']}: {c['why_not']}" if c["not_evaluable"] or c["why_not"] else ""])
        sections.append(report.section("Claims", report.paragraph(CLAIMS_FLOOR_NOTE), report.table(
            rows, ["claim", "what", "threshold's floor", "met [95 %]", "evaluable", "scenarios not meeting it",
                   "not evaluable"])))
    alt = f"ECDFs of t_nu_1pct and z_final and the converged fractions, {'by ' + by if by else 'per case'}"
    sections.append(report.section("Figure", report.figure(fig, alt)))
    failed = [[i, int(case), m["status"], m["message"]] for i, r in sorted(records.items())
              for case, m in sorted(r["cases"].items()) if m["status"] != "completed"]
    sections.append(report.section(
        f"Failed scenarios ({doc['failed']})",
        report.table(failed, ["scenario", "case", "status", "message"]) if failed
        else report.paragraph("Every case of every scenario done completed.")))
    sections.append(report.section("Spec", report.paragraph(f"{spec.source}, hash {spec.hash()}", note=True),
                                   report.preformatted(spec.canonical())))
    return report.page(f"Study {out.name}: {doc['done']} of {doc['scenarios']} scenarios", sections)
