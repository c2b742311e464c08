"""Where a Dask batch's time goes (issue 18; docs/performance.md, figure (i)).

    python benchmarks/tables/dask_overhead.py [--scenarios 150] [--cases 1 2 3 4] [--repeats 3] [--threads 1]

The example study's first --scenarios scenarios (its --cases, metrics only) on a real local
cluster (visp_active.bench.LocalDaskProcesses: a `dask scheduler` and two `dask worker`
processes of --threads threads, warm), run with one scenario per task (how batches ran before
issue 18) and in chunks (visp_active.studies.runners.DASK_TASK_S), beside the local pool of two processes in
a fresh process (bench._timed_study), the three alternately; the Dask runs use a client of this
process, connected once. For each:

- the wall time, and the efficiency: the median over the rounds of the pool's time over this one;
- the tasks, and the CPU time of a scenario in its task (its thread's, counted on the workers);
- the idle time of the busiest worker between its first task and the end, from the task stream;
- Dask's own CPU time: the scheduler's, this process's (the client), and the workers' and their
  nannies' beyond their scenarios', in seconds and as a share of the two cores over the wall time;
  and the same per second of the cluster idle (IDLE_S, before the runs).

First, the scenarios alone here: the CPU time of one, and its share in the case loops, which
release the GIL. Needs psutil (distributed depends on it).
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

import psutil
from distributed import Client, get_task_stream

from visp_active import Study, StudySpec, bench, experiment
from visp_active.studies import runners

IDLE_S = 5.0  # seconds the cluster is watched doing nothing, for what it costs then
MODES = {"one per task": 0.0, "chunks": runners.DASK_TASK_S}  # DASK_TASK_S = 0: every chunk rounds to one


def _count_scenario_cpu() -> None:
    """On a worker: run_scenario adds the CPU time of its thread to run_scenario.cpu."""
    from visp_active.studies import runners as worker_runners

    if hasattr(worker_runners.run_scenario, "cpu"):
        return
    original = worker_runners.run_scenario

    def timed(spec, index):
        start = time.thread_time()
        try:
            return original(spec, index)
        finally:
            timed.cpu += time.thread_time() - start

    timed.cpu = 0.0
    worker_runners.run_scenario = timed


def _scenario_cpu() -> float:
    from visp_active.studies import runners as worker_runners

    return worker_runners.run_scenario.cpu


def _alone(spec: dict) -> tuple[float, float]:
    """CPU seconds of the scenarios run here one after the other (a load on the machine does not
    inflate CPU time as it does wall time), and their share in the case loops."""
    loops = [0.0]

    class Timed(experiment.CaseSimulation):
        def run_steps(self, n):
            start = time.thread_time()
            try:
                return super().run_steps(n)
            finally:
                loops[0] += time.thread_time() - start

    simulation, experiment.CaseSimulation = experiment.CaseSimulation, Timed
    try:
        start = time.process_time()
        for i in range(spec["study"]["scenarios"]):
            runners.run_scenario(spec, i)
        seconds = time.process_time() - start
    finally:
        experiment.CaseSimulation = simulation
    return seconds, loops[0] / seconds


def _idle_in_tasks(stream: list[dict], start: float, end: float) -> float:
    """The longest time a worker spent between its first task and ``end`` not computing."""
    busy: dict[str, float] = {}
    first: dict[str, float] = {}
    for task in stream:
        for part in task["startstops"]:
            if part["action"] == "compute":
                busy[task["worker"]] = busy.get(task["worker"], 0.0) + part["stop"] - part["start"]
                first[task["worker"]] = min(first.get(task["worker"], end), part["start"])
    return max(end - first[w] - busy[w] for w in busy) if busy else 0.0


def _cpu(processes: dict) -> dict:
    return {name: sum(sum(p.cpu_times()[:2]) for p in group) for name, group in processes.items()}


def _dask_run(spec: dict, client, processes: dict, tasks: list) -> dict:
    tasks[0] = 0
    inside = sum(client.run(_scenario_cpu).values())
    before = _cpu(processes)
    with get_task_stream(client) as stream:
        start, clock = time.perf_counter(), time.time()
        Study.from_spec(spec).run(client=client, progress=False)
        wall = time.perf_counter() - start
    cpu = {k: v - before[k] for k, v in _cpu(processes).items()}
    inside = sum(client.run(_scenario_cpu).values()) - inside
    cpu["workers"] -= inside  # what the workers and their nannies spent beyond the scenarios
    return {"wall": wall, "tasks": tasks[0], "inside": inside / spec["study"]["scenarios"],
            "idle": _idle_in_tasks(stream.data, clock, clock + wall), **cpu, "share": sum(cpu.values()) / (2 * wall)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=150)
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="threads of each dask worker")
    args = parser.parse_args()
    spec = bench._example_spec(args.scenarios)
    spec["study"]["cases"] = args.cases
    spec = StudySpec.from_dict(spec).canonical()
    alone, in_loops = _alone(spec)

    tasks = [0]
    finished = runners._DaskBatch._finished

    def counting(self, future):
        tasks[0] += 1
        return finished(self, future)

    runners._DaskBatch._finished = counting
    pool: list[float] = []
    rows: dict[str, list[dict]] = {mode: [] for mode in MODES}
    with bench.LocalDaskProcesses(2, args.threads) as cluster, Client(cluster.address) as client:
        workers = [psutil.Process(p) for p in client.run(os.getpid).values()]
        processes = {"scheduler": [psutil.Process(client.run_on_scheduler(os.getpid))], "client": [psutil.Process()],
                     "workers": workers + [w.parent() for w in workers]}
        client.run(_count_scenario_cpu)
        before = _cpu(processes)
        time.sleep(IDLE_S)
        idle = {k: (v - before[k]) / IDLE_S for k, v in _cpu(processes).items()}
        for _ in range(args.repeats):
            pool.append(bench._timed_study(spec, 2))
            for mode, size in MODES.items():
                runners.DASK_TASK_S = size
                rows[mode].append(_dask_run(spec, client, processes, tasks))
    print(f"{args.scenarios} scenarios x cases {args.cases}, 2 workers of {args.threads} thread(s); a scenario alone: "
          f"{alone / args.scenarios * 1e3:.1f} ms of CPU, {in_loops:.1%} of it in the case loops (GIL released); "
          f"medians of {args.repeats}")
    print(f"{'':<14}{'wall s':>7}{'efficiency':>11}{'tasks':>6}{'scenario ms':>12}{'idle s':>7}   Dask's CPU s: "
          f"scheduler, client, workers, share of the cores")
    print(f"{'idle cluster, CPU s per s':<57}{idle['scheduler']:>15.3f}{idle['client']:>8.3f}{idle['workers']:>9.3f}")
    print(f"{'pool':<14}{statistics.median(pool):>7.2f}")
    for mode, runs in rows.items():
        med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        efficiency = statistics.median(p / r["wall"] for p, r in zip(pool, runs))
        print(f"{mode:<14}{med['wall']:>7.2f}{efficiency:>11.2f}{med['tasks']:>6.0f}{med['inside'] * 1e3:>12.1f}"
              f"{med['idle']:>7.2f}{med['scheduler']:>18.2f}{med['client']:>8.2f}{med['workers']:>9.2f}"
              f"{med['share']:>9.0%}")


if __name__ == "__main__":
    main()
