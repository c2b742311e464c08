"""The method in the loops users run (issue 15): populations of random poses of the user box, in
each loop, and the figures of the issue's "Done when".

    python benchmarks/tables/loops.py geometric --poses 300 --seed 1515
    python benchmarks/tables/loops.py image --rate 30 --poses 300 --seed 1516
    python benchmarks/tables/loops.py viper --poses 300 --seed 1517     # or afma6
    python benchmarks/tables/loops.py displacement [--moves 30 --seed 4646]   # the six moves, or 30 random ones
    python benchmarks/tables/loops.py latency --latency 0.033 --rate 60   # exact features, 33 ms late
    python benchmarks/tables/loops.py jitter --jitter 0.2
    python benchmarks/tables/loops.py orbit [--pose TX TY TZ RX RY RZ]   # case 1's active twist, sampled
    python benchmarks/tables/loops.py bound --robot viper850 --poses 300   # the orbit speed the joint box allows

Each prints its table; --json FILE keeps every pose's outcome. Poses are drawn uniformly in the
box of visp_active.sweep.user_poses (tx, ty +-0.05 m, tz 0.55-0.8 m, rx, ry +-20 deg, rz +-45
deg) from --seed; --claim-poses adds the 24 claim poses. --set KEY=VALUE overrides a key of
data/paper.toml (TOML syntax for the value) for every run.
"""
from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import os
import sys
import tomllib
from pathlib import Path

import numpy as np

BOX_LO = np.array([-0.05, -0.05, 0.55, -20.0, -20.0, -45.0])
BOX_HI = np.array([0.05, 0.05, 0.8, 20.0, 20.0, 45.0])
DISPLACEMENTS = ([0, 0, 0.1], [0.03, 0, 0.1], [0, 0.03, 0.1], [0.03, 0.03, 0.05], [0.02, 0, -0.05], [0, 0, -0.05])


def random_poses(count: int, seed: int) -> list[list[float]]:
    rng = np.random.default_rng(seed)
    return [[round(float(x), 4) for x in rng.uniform(BOX_LO, BOX_HI)] for _ in range(count)]


def random_moves(count: int, seed: int) -> list[list[float]]:
    """Target moves of 2 to 10 cm (uniform length) in uniformly random directions."""
    rng = np.random.default_rng(seed)
    moves = []
    for _ in range(count):
        d = rng.normal(size=3)
        moves.append([round(float(x), 4) for x in d / np.linalg.norm(d) * rng.uniform(0.02, 0.10)])
    return moves


def _overrides(items: list[str]) -> dict:
    table = {}
    for item in items:
        key, _, value = item.partition("=")
        table[key.strip()] = tomllib.loads(f"v = {value}")["v"]
    return table


def _experiment(job: dict):
    """Runs the cases of one job; returns (experiment, None) or (None, reason it could not start)."""
    from visp_active import Case, CaseSimulation, ConfigError, GeometricSensor, PaperExperiment, load_config
    from visp_active.results import CaseResult

    table = dict(job["set"])
    try:
        config = load_config(table, initial_pose=job["pose"], camera_rate=job.get("rate"))
    except ConfigError as err:
        return None, str(err)
    sc = config.scenario
    if job.get("displacement") is not None:
        sc.displacement = np.array(job["displacement"], dtype=float)
        sc.displacement_time = 6.0
        sc.duration = job.get("duration", sc.duration)
    exp = PaperExperiment(sc, mode="image" if job["loop"] == "image" else "geometric", image=config.image)
    cases = job.get("cases", (1, 2, 3, 4))
    if job["loop"] == "exact":  # exact features at the camera rate
        for c in cases:
            log = CaseSimulation(sc, Case(c), GeometricSensor(sc, job["rate"])).run()
            exp.results[c] = CaseResult.from_log(c, log)
    else:
        exp.run(cases=cases, progress=False, threads=1)
    return exp, None


def run_job(job: dict) -> dict:
    from visp_active.sweep import check_claims

    out = {"pose": job["pose"], "displacement": job.get("displacement")}
    try:
        exp, reason = _experiment(job)
    except Exception as err:  # an exception out of a run is an outcome of the method here
        out["error"] = f"{type(err).__name__}: {err}"
        return out
    if exp is None:
        out["unreachable"] = reason
        return out
    m = exp.metrics()["cases"]
    out["cases"] = {c: {k: m[c].get(k) for k in ("status", "message", "converged", "nu0", "nu_final", "z0", "z_final",
                                                  "t_z_10pct", "t_nu_1pct", "v_max", "w_max",
                                                  "joint_margin_min_deg")} for c in m}
    if set(m) == {"1", "2", "3", "4"}:
        out["claims"] = check_claims(exp)
    if job.get("displacement") is not None:
        r1 = exp.results[1]
        after = r1.t >= 6.0
        z = r1.z_norm[after]
        peak = int(np.argmax(z))
        below = np.nonzero(z[peak:] < 0.1 * z[peak])[0]
        out["t_recover"] = float(r1.t[after][peak + below[0]] - 6.0) if below.size else None
        speed = np.linalg.norm(r1.u[:, :3], axis=1)
        out["speed_before_after"] = [float(speed[~after].max()), float(speed[after].max())]
    return out


def run_all(jobs: list[dict], workers: int) -> list[dict]:
    with mp.get_context("fork").Pool(workers) as pool:
        results = []
        for i, r in enumerate(pool.imap(run_job, jobs)):
            results.append(r)
            print(f"\r{i + 1}/{len(jobs)}", end="", file=sys.stderr, flush=True)
        print(file=sys.stderr)
    return results


def _ended(case: dict, statuses: tuple[str, ...]) -> bool:
    return case["status"] in statuses


def _rel(case: dict) -> float:
    return case["nu_final"] / case["nu0"] if case["nu_final"] is not None and case["nu0"] else math.inf


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def report_geometric(results: list[dict], claims_count: int) -> dict:
    from visp_active.sweep import CLAIMS

    claim, rnd = results[:claims_count], results[claims_count:]
    figures = {}
    for name, group in (("claim poses", claim), ("random poses", rnd)):
        if not group:
            continue
        ok = [r for r in group if "claims" in r]
        failed = {k: [i for i, r in enumerate(ok) if not r["claims"][k]] for k in CLAIMS}
        all_hold = sum(all(r["claims"].values()) for r in ok)
        print(f"{name}: {len(group)} poses, all claims hold at {all_hold} ({_pct(all_hold / len(group))})")
        for k, idx in failed.items():
            print(f"  {k:22s} fails at {len(idx):3d}" + (f"  {idx[:12]}" if idx else ""))
        errors = [r for r in group if "error" in r]
        if errors:
            print(f"  exceptions: {len(errors)}: {errors[0]['error']}")
        v = np.array([r["cases"]["1"]["v_max"] for r in ok])
        w = np.array([r["cases"]["1"]["w_max"] for r in ok])
        print(f"  case 1 peak speeds p95: {np.percentile(v, 95):.2f} m/s, {np.percentile(w, 95):.2f} rad/s; "
              f"max {v.max():.2f}, {w.max():.2f}")
        diverged = [r for r in ok if any(c["status"] == "diverged" for c in r["cases"].values())]
        print(f"  poses with a diverged case: {len(diverged)}")
        figures[name] = {"poses": len(group), "all_hold": all_hold, "fails": {k: len(v_) for k, v_ in failed.items()},
                         "v_p95": float(np.percentile(v, 95)), "w_p95": float(np.percentile(w, 95))}
    return figures


def report_rate(results: list[dict], claims_count: int) -> dict:
    figures = {}
    for name, group in (("claim poses", results[:claims_count]), ("random poses", results[claims_count:])):
        if not group:
            continue
        errors = [r for r in group if "error" in r]
        ran = [r for r in group if "cases" in r]
        line = {}
        for c in ("1", "3", "4"):
            cs = [r["cases"][c] for r in ran if c in r["cases"]]
            if not cs:
                continue
            div = sum(x["status"] == "diverged" for x in cs)
            notconv = sum(x["status"] == "completed" and _rel(x) > 5e-3 for x in cs)
            statuses = sorted({x["status"] for x in cs})
            line[c] = {"diverged": div, "not_converged": notconv, "statuses": statuses}
            print(f"{name} case {c}: {len(cs)} runs, diverged {div} ({_pct(div / len(group))}), completed but "
                  f"above 5e-3 nu0 {notconv}; statuses {statuses}")
        if errors:
            print(f"{name}: {len(errors)} exceptions, e.g. {errors[0]['error']}")
        figures[name] = {"poses": len(group), "exceptions": len(errors), "cases": line}
    return figures


def report_arm(results: list[dict]) -> dict:
    unreachable = [r for r in results if "unreachable" in r or (r.get("cases") and r["cases"]["1"]["status"] == "unreachable")]
    reach = [r for r in results if "cases" in r and r not in unreachable]
    errors = [r for r in results if "error" in r]
    print(f"{len(results)} poses: {len(reach)} ran, {len(unreachable)} unreachable, {len(errors)} exceptions")
    c1 = [r["cases"]["1"] for r in reach]
    z = np.array([x["z_final"] for x in c1], dtype=float)
    tz = np.array([x["t_z_10pct"] if x["t_z_10pct"] is not None else 12.0 for x in c1])
    ratio = np.array([(r["cases"]["1"]["t_nu_1pct"] or 12.0) / (r["cases"]["4"]["t_nu_1pct"] or 12.0) for r in reach])
    stops = {c: sum(r["cases"][c]["status"] in ("joint_limit", "singularity") for r in reach) for c in "1234"}
    print(f"case 1: median z_final {np.median(z):.3g}, median t_z_10pct {np.median(tz):.3g} s (never = 12), "
          f"median t1/t4 {np.median(ratio):.3g}")
    print(f"ended at a joint limit or singularity: " + ", ".join(f"case {c} {n} ({_pct(n / max(1, len(reach)))})"
                                                                  for c, n in stops.items()))
    return {"ran": len(reach), "unreachable": len(unreachable), "z_final_median": float(np.median(z)),
            "t_z_10pct_median": float(np.median(tz)), "t1_t4_median": float(np.median(ratio)), "stops": stops}


def report_displacement(results: list[dict]) -> dict:
    rows = []
    for r in results:
        m = r["cases"]
        conv = {c: _rel(m[c]) <= 1e-4 for c in "134"}  # the claims' tolerance
        ratio = m["2"]["z_final"] / m["1"]["z_final"] if "2" in m and m["1"]["z_final"] else math.inf
        rec = r["t_recover"]
        before, after = r["speed_before_after"]
        ok = rec is not None and rec <= 1.5 and all(conv.values()) and after <= 1.5 * before
        print(f"{str(r['displacement']):26s} t_recover {rec if rec is None else round(rec, 3)!s:6s} s, "
              f"z2/z1 {ratio:9.3g}, under 1e-4 nu0 1/3/4 {conv['1']}/{conv['3']}/{conv['4']}, "
              f"case 1 nu_final/nu0 {_rel(m['1']):.2g}, peak speed {before:.2f} -> {after:.2f} m/s  "
              f"{'ok' if ok else 'FAIL'}")
        rows.append({"displacement": r["displacement"], "t_recover": rec, "z2_over_z1": ratio, "converge": conv,
                     "speeds": [before, after], "ok": ok})
    print(f"cases 1, 3, 4 under 1e-4 nu0: {sum(all(r['converge'].values()) for r in rows)} of {len(rows)}; "
          f"case 1 |z| under 10 % of its peak within 1.5 s: "
          f"{sum(r['t_recover'] is not None and r['t_recover'] <= 1.5 for r in rows)}; "
          f"peak speed after at most 1.5 x before: {sum(r['speeds'][1] <= 1.5 * r['speeds'][0] for r in rows)}")
    return {"rows": rows}


def report_bound(poses, table, kind: str) -> dict:
    """What the arm allows, at each pose's initial configuration: the largest lateral speed of an
    orbit about the target within its joint box (OrbitExcitation.reachable_speed from rest, the
    best of its directions, at most active.orbit_speed), and the t_z_10pct it would give if held
    from the start, Phi = sqrt(alpha) lambda t = 3.89 ((1 + Phi) e^-Phi = 0.1): an estimate of the
    arm's capacity, not a strict bound (the main task's share and the path are left out)."""
    from visp_active import InteractionMatrix, OrbitExcitation, TwistProjection, make_robot

    speeds, times = [], []
    for pose in poses:
        config = load_config_for(table, pose, kind)
        sc = config.scenario
        try:
            robot = make_robot(sc.robot, sc.cMo)
        except ValueError:
            continue
        s, chi = sc.project(sc.cMo)
        limits = robot.motion_limits()
        bounds = TwistProjection()
        A, b = np.asarray(limits.rates), np.asarray(limits.rate_bound)
        for row, c in zip(A, b):
            bounds.add_bound(row, c)
            bounds.add_bound(-row, c)
        orbit = OrbitExcitation(sc.turn_rate)
        orbit.update(InteractionMatrix.compute(s, chi), np.zeros((0, 6)), bounds, np.zeros(6), sc.orbit_speed, sc.dt)
        speeds.append(orbit.reachable_speed)
        times.append(3.89 / (math.sqrt(sc.alpha) * orbit.reachable_speed))
    p = lambda x, q: float(np.percentile(x, q))  # noqa: E731
    print(f"{len(speeds)} reachable poses: orbit speed the joint box allows at the start, median {p(speeds, 50):.3f} m/s "
          f"(p10 {p(speeds, 10):.3f}, p90 {p(speeds, 90):.3f}); t_z_10pct if held from the start, median "
          f"{p(times, 50):.3f} s (p10 {p(times, 10):.3f}, p90 {p(times, 90):.3f})")
    return {"speed_median": p(speeds, 50), "t_z_10pct_median": p(times, 50)}


def load_config_for(table, pose, kind):
    from visp_active import load_config

    return load_config({**table, "robot.kind": kind}, initial_pose=pose)


def report_orbit(pose, table) -> None:
    """Case 1's active phase at one pose: the share of the twist in L's two weakest directions
    (the orbits about the target) and the direction of Omega_0, every 50 ms."""
    from visp_active import InteractionMatrix, PaperExperiment, load_config

    config = load_config(table, initial_pose=pose)
    r = PaperExperiment(config.scenario).run(cases=[1], progress=False).results[1]
    on = np.nonzero(r.active)[0]
    for k in range(on[0], on[-1] + 1, round(0.05 / config.scenario.dt)):
        s, u = r.s[k], r.u[k]
        if np.linalg.norm(u) < 1e-6:
            continue
        _, _, vt = np.linalg.svd(InteractionMatrix.compute(s, r.chi_hat[k]))
        share = np.linalg.norm(vt[-2:] @ u) / np.linalg.norm(u)
        omega = np.array([s[0] * u[2] - u[0], s[1] * u[2] - u[1]])
        print(f"t {r.t[k]:.2f} s: {100 * share:3.0f} % of the twist in the orbits, Omega_0 at "
              f"{np.degrees(np.arctan2(omega[1], omega[0])):6.1f} deg, |z| / |z0| {r.z_norm[k] / r.z_norm[0]:.3f}")


def main(argv=None) -> int:
    from visp_active.sweep import claim_poses

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("loop", choices=["geometric", "exact", "image", "viper", "afma6", "displacement", "latency",
                                    "jitter", "orbit", "bound"])
    p.add_argument("--robot", default="viper850", help="bound: the arm (viper850 or afma6)")
    p.add_argument("--pose", type=float, nargs=6, default=[0.05, -0.03, 0.65, 10.0, -15.0, 30.0],
                   help="orbit: the initial pose (the default scenario's)")
    p.add_argument("--poses", type=int, default=300)
    p.add_argument("--seed", type=int, default=1515)
    p.add_argument("--claim-poses", action="store_true", help="the 24 claim poses first")
    p.add_argument("--rate", type=float, default=30.0, help="camera rate (exact, image, latency)")
    p.add_argument("--latency", type=float, default=0.033)
    p.add_argument("--jitter", type=float, default=0.2)
    p.add_argument("--moves", type=int, default=0,
                   help="displacement: this many random moves of 2 to 10 cm (from --seed), runs of 16 s, "
                        "instead of the six fixed ones")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", type=Path)
    args = p.parse_args(argv)
    table = _overrides(args.set)
    if args.loop == "orbit":
        report_orbit(args.pose, table)
        return 0
    if args.loop == "bound":
        report_bound(random_poses(args.poses, args.seed), table, args.robot)
        return 0
    claims = claim_poses() if args.claim_poses else []
    poses = claims + random_poses(args.poses, args.seed)
    loop = args.loop
    base = {"set": table, "loop": "geometric"}
    if loop == "geometric":
        jobs = [{**base, "pose": q} for q in poses]
    elif loop in ("exact", "image"):
        jobs = [{**base, "loop": loop, "rate": args.rate, "pose": q, "cases": (1, 3, 4)} for q in poses]
    elif loop in ("viper", "afma6"):
        kind = "viper850" if loop == "viper" else "afma6"
        jobs = [{**base, "set": {**table, "robot.kind": kind}, "pose": q} for q in poses]
    elif loop == "displacement":
        default = [0.05, -0.03, 0.65, 10.0, -15.0, 30.0]
        moves = random_moves(args.moves, args.seed) if args.moves else DISPLACEMENTS
        jobs = [{**base, "pose": default, "displacement": d, "duration": 16.0 if args.moves else 12.0,
                 "cases": (1, 3, 4) if args.moves else (1, 2, 3, 4)} for d in moves]
    elif loop == "latency":  # exact features at the camera rate, late: the claims are geometric mode's
        jobs = [{**base, "loop": "exact", "rate": args.rate, "pose": q,
                 "set": {**table, "camera.latency": args.latency}} for q in poses]
    else:
        jobs = [{**base, "pose": q, "set": {**table, "simulation.period_jitter": args.jitter}} for q in poses]
    results = run_all(jobs, args.workers)
    count = len(claims)
    if loop in ("geometric", "latency", "jitter"):
        figures = report_geometric(results, count)
    elif loop in ("exact", "image"):
        figures = report_rate(results, count)
    elif loop in ("viper", "afma6"):
        figures = report_arm(results)
    else:
        figures = report_displacement(results)
    if args.json:
        args.json.write_text(json.dumps({"args": vars(args) | {"json": str(args.json)}, "figures": figures,
                                         "results": results}, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
