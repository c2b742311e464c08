"""The metrics of the default scenario, kept in tests/data/reference_metrics.json so that a change
that should not move any number (a refactor, a speed-up) is caught.

Regenerate only when a change is meant to alter the results, and say so in its commit:
    python tests/python/reference.py [geometric] [image]
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from visp_active import PaperExperiment
from visp_active._io import json_safe

PATH = Path(__file__).resolve().parents[1] / "data" / "reference_metrics.json"
MODES = ("geometric", "image")


def measure(mode: str) -> dict:
    return json_safe(PaperExperiment.from_config(mode=mode).run(progress=False).metrics())


# Residuals of a converged run (nu_final is about 1e-9 nu0, z_3s 1e-3 z0) carry the rounding of the state at the
# scale of their quantity, not at their own: they are compared relative to that scale. A reordering
# of floating-point operations moves the whole trajectory by about 1e-13 of each quantity's scale
# (4e-12 at most, measured between the SVD and the Cholesky builds of issue 11), which is 1e-8 of
# nu_final and 1e-5 of case 3's z_final.
SCALE_OF = {"nu_final": "nu0", "nu_true_final": "nu0", "z_final": "z0", "z_3s": "z0"}
# The decay rate is the slope of log nu over the last second, where nu is such a residual: log nu
# there carries the rounding of nu relative to nu itself (2e-8 measured), so the slope agrees to
# about 1e-8 (5e-9 measured); 1e-6 leaves two orders of magnitude.
REL_OF = {"nu_decay_rate": 1e-6}


def differences(reference: dict, measured: dict, rel: float) -> list[str]:
    """Where two metrics documents differ: numbers beyond ``rel`` relative (to the scale of the
    quantity for the residuals, SCALE_OF), anything else at all."""
    out = []
    for case, ref in reference["cases"].items():
        got = measured["cases"][case]
        for key, a in ref.items():
            b = got.get(key)
            numbers = isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool)
            if numbers:
                tol = REL_OF.get(key, rel)
                scale = abs(ref[SCALE_OF[key]]) if key in SCALE_OF else 0.0
                same = math.isclose(a, b, rel_tol=tol, abs_tol=tol * scale)
            else:
                same = a == b
            if not same:
                out.append(f"case {case} {key}: reference {a!r}, now {b!r}")
    return out


if __name__ == "__main__":
    import sys

    modes = sys.argv[1:] or list(MODES)  # e.g. `reference.py image`: regenerate that mode only
    if not set(modes) <= set(MODES):
        sys.exit(f"usage: reference.py [{' | '.join(MODES)}]...")
    document = json.loads(PATH.read_text()) if PATH.exists() else {}
    document.update({mode: measure(mode) for mode in modes})
    PATH.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {', '.join(modes)} into {PATH}")
