"""A study's results as a table: one row per scenario and case."""
from __future__ import annotations

from ..sweep import CONVERGED_TOLERANCE as STRICT_TOLERANCE
from .spec import StudySpec

__all__ = ["METRICS", "STRICT", "STRICT_TOLERANCE", "TIMES", "never_is_duration", "results_frame"]

METRICS = ("t_nu_1pct", "t_z_10pct", "nu_final_rel", "z_final")
# "converged" means one thing in every output: nu_final <= simulation.converged_tolerance nu0, the
# record's own flag. The paper's stricter figure is a field of its own name.
TIMES = ("t_nu_1pct", "t_z_10pct")  # a run that never gets there counts as the duration
STRICT = "reached_1e-4"  # nu_final <= STRICT_TOLERANCE nu0: the claims' own threshold (visp_active.sweep)


def results_frame(spec: StudySpec, records: dict[int, dict]):
    import pandas as pd

    rows = []
    for index, record in sorted(records.items()):
        varied = {}
        for key in spec.vary:
            value = record["parameters"].get(key)
            if isinstance(value, list):
                varied.update({f"{key}[{j}]": v for j, v in enumerate(value)})
            else:
                varied[key] = value
        for case, m in sorted(record["cases"].items()):
            nu_rel = m["nu_final"] / m["nu0"] if m["nu_final"] is not None and m["nu0"] else None
            row = {"scenario": index, "case": int(case), **varied, **m, "nu_final_rel": nu_rel,
                   STRICT: nu_rel is not None and nu_rel <= STRICT_TOLERANCE}
            row["scenario"], row["case"] = index, int(case)  # the columns of the table, whatever a record holds
            rows.append(row)
    frame = pd.DataFrame(rows)
    # one column order whoever wrote the table (records fresh from a run or read back sorted):
    # the scenario, the case, the varied keys by name, then the fields by name
    varied = [c for key in sorted(spec.vary) for c in frame.columns if c == key or c.startswith(key + "[")]
    first = ["scenario", "case", *varied]
    frame = frame[[c for c in first if c in frame] + sorted(c for c in frame.columns if c not in first)]
    if "converged" in frame:  # one meaning: simulation.converged_tolerance (a record's "converged")
        frame["converged"] = frame["converged"].fillna(False).astype(bool)
    return frame


def never_is_duration(frame, duration: float):
    """The table with its times of runs that never got there set to the duration (as the medians count them)."""
    return frame.assign(**{k: frame[k].fillna(duration) for k in TIMES if k in frame})
