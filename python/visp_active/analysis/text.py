"""The console's and the reports' numbers, written one way: a fraction with its interval, an
estimate with its interval, a table's aligned columns."""
from __future__ import annotations

import math

__all__ = ["NEVER", "aligned", "estimate_text", "fraction_text"]

NEVER = "never"  # a time a run never reached, in the console and the reports (null in the JSON files)


def fraction_text(p: float | None, ci) -> str:
    if p is None:
        return "-"
    return f"{100 * p:.1f}% [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def estimate_text(x: float | None, ci, digits: int = 3) -> str:
    """x [low, high]: x to ``digits`` significant digits and its interval to the same decimals; a
    small or large x with its power of ten written once ("1.17 [0.89, 1.63]e-04")."""
    if x is None:
        return "-"
    if x == 0:
        return f"0 [{ci[0]:.{digits}g}, {ci[1]:.{digits}g}]"
    e = math.floor(math.log10(abs(x)))
    scaled = not 1e-2 <= abs(x) < 1e3
    scale = 10.0 ** e if scaled else 1.0
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(x) / scale)))
    low, mid, high = (f"{v / scale:.{decimals}f}" for v in (ci[0], x, ci[1]))
    return f"{mid} [{low}, {high}]" + (f"e{e:+03d}" if scaled else "")


def aligned(header: list[str], rows: list[list[str]]) -> list[str]:
    """A table's lines, its first column left-aligned and the others right-aligned."""
    widths = [max(len(r[j]) for r in [header, *rows]) for j in range(len(header))]
    return ["  ".join(v.ljust(w) if j == 0 else v.rjust(w) for j, (v, w) in enumerate(zip(r, widths))).rstrip()
            for r in [header, *rows]]
