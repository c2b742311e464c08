"""The paper's claims over a study: each claim of visp_active.sweep.CLAIMS told per scenario
from its record (sweep.claims_of), counted with its Wilson interval, the scenarios that fail it."""
from __future__ import annotations

from ..studies.spec import StudySpec
import statistics
from collections import Counter

from ..sweep import CLAIM_CASES, CLAIMS, FLOOR_CLAIMS, verdicts_of
from . import stats
from .text import estimate_text, fraction_text

__all__ = ["CLAIMS_FLOOR_NOTE", "LISTED", "claim_lines", "floor_text", "study_claims", "wilson_interval"]

#: what nu_floor is, said once above the claims (console and report)
CLAIMS_FLOOR_NOTE = ("nu_floor: the sensor's error at the goal (metrics.json), 0 for exact features (geometric "
                     "mode, where the thresholds are the geometric ones); in image mode the RMS norm of the detected "
                     "corners' error over views within a pixel of the desired pose. Measured features hold nu near "
                     "it, so the claims on nu are judged against it.")
LISTED = 20  # scenarios that fail a claim, listed in the console (all of them in summary.json and report.html)


def wilson_interval(successes: int, trials: int) -> list[float] | None:
    """The Wilson 95 % interval of a fraction as JSON holds it (None for no trials)."""
    interval = stats.wilson(int(successes), int(trials))
    return None if interval is None else list(interval)


def study_claims(spec: StudySpec, records: dict[int, dict]) -> dict:
    """Each claim of visp_active.sweep.CLAIMS over the scenarios done, from each record's metrics
    by sweep.verdicts_of (the sweep's definition): how many scenarios it can be told for
    ("evaluable"), how many meet it, the fraction with its Wilson interval, the scenarios that do
    not ("not_met", every one of them), how many it cannot be told for ("not_evaluable") and why
    ("why_not": each reason with its count); for a claim whose thresholds are in nu_floor
    (sweep.FLOOR_CLAIMS), the floors its scenarios had ("nu_floor": median, min, max)."""
    verdicts = {i: verdicts_of(r["cases"]) for i, r in sorted(records.items())}
    doc = {}
    for key, text in CLAIMS.items():
        told = {i: v[key][0] for i, v in verdicts.items() if v[key][0] is not None}
        reasons = Counter(v[key][1] for v in verdicts.values() if v[key][0] is None)
        met = sum(told.values())
        entry = {"claim": text, "cases": list(CLAIM_CASES[key]), "evaluable": len(told), "met": met,
                 "fraction": met / len(told) if told else None, "fraction_ci": wilson_interval(met, len(told)),
                 "not_met": [i for i, ok in told.items() if not ok], "not_evaluable": len(verdicts) - len(told),
                 "why_not": "; ".join(f"{why} ({n})" for why, n in reasons.most_common()) or None,
                 "nu_floor": None}
        if missing := [c for c in CLAIM_CASES[key] if c not in spec.cases]:
            entry["why_not"] = (f"needs case{'s' if len(missing) > 1 else ''} {', '.join(map(str, missing))}, which "
                                f"this study did not run")
        if key in FLOOR_CLAIMS:
            floors = [m["nu_floor"] for i in told for c, m in records[i]["cases"].items()
                      if int(c) in CLAIM_CASES[key] and m.get("nu_floor") is not None]
            if floors:
                entry["nu_floor"] = {"median": statistics.median(floors), "min": min(floors), "max": max(floors)}
        doc[key] = entry
    return doc


def floor_text(floor: dict | None) -> str:
    """The nu_floor a claim's thresholds used, for the console and the report: "nu_floor 0 (exact
    features)", or its median [min, max] over the scenarios."""
    if floor is None:
        return ""
    if floor["max"] == 0:
        return "nu_floor 0 (exact features)"
    return f"nu_floor {estimate_text(floor['median'], [floor['min'], floor['max']])} (median [min, max]: the sensor's " \
           f"error at the goal)"


def claim_lines(claims: dict, listed: int = LISTED) -> list[str]:
    """One line per claim: the fraction of scenarios meeting it [Wilson interval] and the first
    ``listed`` of those that do not, or why it cannot be told."""
    width = max(map(len, claims))
    lines = []
    for key, c in claims.items():
        if not c["evaluable"]:
            lines.append(f"{key:<{width}}  not evaluable: {c['why_not']}")
            continue
        text = f"{key:<{width}}  {fraction_text(c['fraction'], c['fraction_ci'])} of {c['evaluable']}"
        failing = c["not_met"]
        if failing:
            more = f" and {len(failing) - listed} more (all in summary.json)" if len(failing) > listed else ""
            text += f"; not met: {', '.join(map(str, failing[:listed]))}{more}"
        if c["not_evaluable"]:
            text += f"; not evaluable for {c['not_evaluable']} other scenarios: {c['why_not']}"
        if floor := floor_text(c.get("nu_floor")):
            text += f"; {floor}"
        lines.append(text)
    return lines
