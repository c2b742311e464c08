"""The paper's claims over a study: each claim of visp_active.sweep.CLAIMS told per scenario
from its record (sweep.claims_of), counted with its Wilson interval, the scenarios that fail it."""
from __future__ import annotations

from ..studies.spec import StudySpec
from ..sweep import CLAIM_CASES, CLAIMS, claims_of
from . import stats
from .text import fraction_text

__all__ = ["LISTED", "claim_lines", "study_claims", "wilson_interval"]

LISTED = 20  # scenarios that fail a claim, listed in the console (all of them in summary.json and report.html)


def wilson_interval(successes: int, trials: int) -> list[float] | None:
    """The Wilson 95 % interval of a fraction as JSON holds it (None for no trials)."""
    interval = stats.wilson(int(successes), int(trials))
    return None if interval is None else list(interval)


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
                 "fraction": met / len(told) if told else None, "fraction_ci": wilson_interval(met, len(told)),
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
        lines.append(text)
    return lines
