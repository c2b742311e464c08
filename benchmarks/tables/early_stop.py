"""Early stop against full runs over a study: the spec run twice, study.early_stop true and false,
and what the stop changes, case by case.

    python benchmarks/tables/early_stop.py data/image-study.toml [--workers K]

Prints how many runs the stop ends before the duration and, over every run, the largest
difference of each final metric between the stopped and the full run (nu's in the run's nu_floor,
z's in 1/m and relative to the full run's), how many time metrics and claims are the same.
"""
from __future__ import annotations

import argparse
import statistics
import tomllib
from pathlib import Path

from visp_active.study import Study
from visp_active.sweep import verdicts_of

TIMES = ("t_nu_1pct", "t_nu_reached", "t_z_10pct", "t_z_20pct", "t_switch", "t_classical", "t_active_end")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", type=Path)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    spec = tomllib.loads(args.spec.read_text())
    runs = {}
    for early in (True, False):
        doc = {**spec, "study": {**spec["study"], "early_stop": early}}
        runs[early] = Study.from_spec(doc).run(workers=args.workers, progress=True).records
    duration = {}
    ended, t_end, nu, nu_true, z, times, same_times = 0, [], [], [], [], 0, 0
    claims_same = claims = 0
    for i, full in runs[False].items():
        cut = runs[True][i]
        for c, a in full["cases"].items():
            b = cut["cases"][c]
            duration = a["t_end"]
            if b["early_stop"]:
                ended += 1
                t_end.append(b["t_end"])
            floor = a["nu_floor"]
            nu.append(abs(b["nu_final"] - a["nu_final"]) / floor)
            nu_true.append(abs(b["nu_true_final"] - a["nu_true_final"]) / floor)
            z.append((c, abs(b["z_final"] - a["z_final"]), abs(b["z_final"] - a["z_final"]) / (a["z_final"] or 1)))
            for key in TIMES:
                times += 1
                same_times += a.get(key) == b.get(key)
        va, vb = verdicts_of(full["cases"]), verdicts_of(cut["cases"])
        claims += len(va)
        claims_same += sum(va[k] == vb[k] for k in va)
    total = len(nu)
    print(f"{args.spec}: {len(runs[False])} scenarios, {total} case runs of {duration:g} s")
    print(f"  stopped early: {ended} of {total} ({100 * ended / total:.0f} %), t_end median "
          f"{statistics.median(t_end) if t_end else float('nan'):.2f} s [{min(t_end, default=float('nan')):.2f}, "
          f"{max(t_end, default=float('nan')):.2f}]")
    print(f"  |nu_final stopped - full| / nu_floor: max {max(nu):.3f}, median {statistics.median(nu):.3f}")
    print(f"  |nu_true_final stopped - full| / nu_floor: max {max(nu_true):.3f}, median {statistics.median(nu_true):.3f}")
    for cases, what in (("12", "the observer's estimate"), ("34", "chi_hat fixed: z is the pose's depth error")):
        dz = [d for c, d, _ in z if c in cases]
        rel = [r for c, _, r in z if c in cases]
        print(f"  cases {', '.join(cases)} ({what}): |z_final stopped - full| max {max(dz):.2e} 1/m, median "
              f"{statistics.median(dz):.2e}; over z_final full: max {max(rel):.2e}, median {statistics.median(rel):.2e}")
    print(f"  time metrics equal: {same_times} of {times}; claims' verdicts equal: {claims_same} of {claims}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
