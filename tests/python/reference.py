"""The metrics of the default scenario, kept in tests/data/reference_metrics.json so that a change
that should not move any number (a refactor, a speed-up) is caught.

Regenerate only when a change is meant to alter the results, and say so in its commit:
    python tests/python/reference.py
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from visp_active import PaperExperiment
from visp_active.experiment import _json_safe

PATH = Path(__file__).resolve().parents[1] / "data" / "reference_metrics.json"
MODES = ("geometric", "image")


def measure(mode: str) -> dict:
    return _json_safe(PaperExperiment.from_config(mode=mode).run(progress=False).metrics())


def differences(reference: dict, measured: dict, rel: float) -> list[str]:
    """Where two metrics documents differ: numbers beyond ``rel`` relative, anything else at all."""
    out = []
    for case, ref in reference["cases"].items():
        got = measured["cases"][case]
        for key, a in ref.items():
            b = got.get(key)
            numbers = isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool)
            if numbers and not math.isclose(a, b, rel_tol=rel, abs_tol=0.0) or not numbers and a != b:
                out.append(f"case {case} {key}: reference {a!r}, now {b!r}")
    return out


if __name__ == "__main__":
    PATH.write_text(json.dumps({mode: measure(mode) for mode in MODES}, indent=1) + "\n")
    print(f"wrote {PATH}")
