"""Where a study's scenarios run: here, a local pool of fork-server workers, or a Dask cluster in
chunks of scenarios; each yields the records as they finish."""
from __future__ import annotations

import contextlib
import ctypes
import importlib.machinery
import itertools
import json
import logging
import math
import multiprocessing.context
import os
import re
import signal
import statistics
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from typing import Any, Iterable, Iterator

from .. import _io
from ..config import ConfigError, config_items, short
from ..experiment import PaperExperiment
from .journal import failed_record, representable
from .spec import StudySpec, spec_from_canonical

__all__ = ["check_scheduler_address", "connect_scheduler", "execute", "run_scenario", "workers_for"]

def run_scenario(spec: str | dict, index: int) -> dict:
    """Runs scenario ``index`` of a study (its canonical spec as JSON text or dict): the record of
    runs.jsonl, {"scenario" (the index), "spec", "parameters" (every setting), "cases": {case: metrics}}, and, for the
    scenarios of study.series, "series": {case: {name: list}} every series_every steps.

    Deterministic: the same spec and index give the same record, on any machine running this build.
    """
    spec = spec_from_canonical(spec if isinstance(spec, str) else json.dumps(spec, sort_keys=True))
    try:
        config = spec.config(index)
    except ConfigError as err:  # a draw inside a box the checks of its corners did not foresee
        return failed_record(spec, index, "invalid", str(err))
    image = config.image if spec.mode == "image" else None
    exp = PaperExperiment(config.scenario, mode=spec.mode, image=image)
    exp.run(cases=spec.cases, progress=False, threads=1)
    cases = {str(c): {k: representable(v) if isinstance(v, float) else v for k, v in r.metrics().items()}
             for c, r in sorted(exp.results.items())}
    record = {"scenario": index, "spec": spec.hash()[:16], "parameters": config_items(config.scenario, image),
              "cases": cases}
    if index in spec.series:
        record["series"] = {str(c): {"t": r.t, "nu": r.nu, "z_norm": r.z_norm, "phase": r.phase, "u": r.u}
                            for c, r in exp.results.items()}
    return _io.json_safe(record)


WORKERS_PER_CORE = 4  # the most local workers: this many per core (and never more than the scenarios left)


def workers_for(workers: int | None, remaining: int) -> int:
    """The local pool's size: ``workers`` (default: the cores), at most the scenarios left and
    WORKERS_PER_CORE per core; ValueError for anything but a positive integer."""
    cores = os.cpu_count() or 1
    if workers is None:
        workers = cores
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    return max(1, min(workers, remaining, WORKERS_PER_CORE * cores))


CONNECT_TIMEOUT_S = 10  # distributed.Client's timeout to reach the scheduler
HANDSHAKE_MARGIN_S = 5  # the handshake after it, bounded as a whole with it
NO_WORKER_TIMEOUT_S = 60  # a batch with no worker this long ends (exit 3) instead of waiting forever


def execute(spec: StudySpec, todo: Iterable[int], remaining: int, workers: int | None, client,
             inherited: tuple[int, ...] = (), stats: dict | None = None,
             no_worker_timeout: float = NO_WORKER_TIMEOUT_S) -> Iterator[dict]:
    """Records of the scenarios ``todo`` (``remaining`` of them), as they finish; ``inherited``:
    this process's file descriptors that the workers must not keep open (the study folder's lock
    and journal); ``stats``: on a Dask ``client``, gets what the cluster lost (_DaskBatch), which
    ends (EnvironmentFailure) after ``no_worker_timeout`` s without a worker."""
    workers = workers_for(workers, max(1, remaining))
    if remaining == 0:
        return
    text = json.dumps(spec.canonical(), sort_keys=True)
    if client is not None:
        yield from _DaskBatch(spec, text, todo, remaining, client, {} if stats is None else stats, no_worker_timeout)
        return
    if workers == 1:
        for i in todo:
            yield run_scenario(text, i)
        return
    pool = _pool(workers, inherited)
    try:
        yield from _bounded(pool, text, todo, 4 * workers)
    except BaseException:  # interrupted or failed: the workers are stopped, not waited for
        for process in list(getattr(pool, "_processes", {}).values()):
            process.kill()
        manager = getattr(pool, "_executor_manager_thread", None)
        pool.shutdown(wait=False, cancel_futures=True)
        # Python 3.11's exit hook wakes the pool's manager thread through a pipe the thread may be
        # closing at that moment ("Exception ignored ... Bad file descriptor" on stderr, fixed in
        # 3.12): with its workers killed the thread ends at once, so it is waited for here.
        if manager is not None:
            manager.join(timeout=10)
        raise
    pool.shutdown(wait=True)


def _pool(workers: int, inherited: tuple[int, ...]) -> ProcessPoolExecutor:
    """The local pool. Its workers are forked from this process when it runs no other thread:
    they start at once, with ViSP's libraries already loaded. Otherwise (a notebook, a program
    with threads of its own) fork could copy a lock another thread holds, and they come from a
    fork server, a fresh interpreter that first loads the ~270 shared libraries ViSP links
    (0.4 s on the 2-core reference machine, a tenth of a 100-scenario study), and that never
    imports the caller's script (_WorkerContext)."""
    if threading.active_count() == 1:
        method, context = "fork", get_context("fork")
    else:
        method, context = "forkserver", _WorkerContext()
    return ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_worker_init, initargs=(method, os.getpid(), inherited))


_MAIN_LOCK = threading.Lock()


class _WorkerProcess(multiprocessing.context.ForkServerProcess):
    """A fork server's process that does not import the caller's __main__. multiprocessing
    re-runs the main script in every new interpreter (to find functions pickled from it), so a
    script calling Study.run() without an ``if __name__ == "__main__":`` guard would run again in
    each worker and start pools of its own there. A worker runs only visp_active's functions:
    while it is started, __main__ is given a spec named "__main__", which multiprocessing reads
    as "nothing to import"."""

    def start(self):
        main = sys.modules["__main__"]
        with _MAIN_LOCK:
            had, spec = hasattr(main, "__spec__"), getattr(main, "__spec__", None)
            main.__spec__ = importlib.machinery.ModuleSpec("__main__", None)
            try:
                super().start()
            finally:
                if had:
                    main.__spec__ = spec
                else:
                    del main.__spec__


class _WorkerContext(multiprocessing.context.ForkServerContext):
    """The fork server's start method, with _WorkerProcess as its Process."""

    Process = _WorkerProcess


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _worker_init(method: str, batch: int, inherited: tuple[int, ...]) -> None:
    """A worker dies with its parent (the batch, or the fork server, which exits with the
    batch): killed alone, a batch leaves no orphan blocked forever on its task queue. A forked
    worker also closes its copies of the folder's lock and journal, which would keep the folder
    locked while it lives."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the batch's to handle: it stops the workers
    if method == "fork":
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the batch's handler, which would raise here
        for fd in inherited:
            os.close(fd)
    if ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if method == "fork" and os.getppid() != batch:  # the batch died before prctl
        os._exit(1)


SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler_address(address: Any) -> str:
    """A Dask scheduler's address as --scheduler takes it: [SCHEME://]HOST:PORT (SCHEME one of
    SCHEDULER_SCHEMES, tcp by default; HOST a name, an IPv4 address or a bracketed IPv6 one; PORT
    1 to 65535). ConfigError naming it otherwise: checked before anything is written."""
    import re

    def bad(reason):
        raise ConfigError(f"--scheduler {short(address)}: {reason}; expected tcp://HOST:PORT")

    if not isinstance(address, str) or not address.strip():
        bad("an empty address")
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme not in SCHEDULER_SCHEMES:
        bad(f"unknown scheme {scheme!r} (known: {', '.join(SCHEDULER_SCHEMES)})")
    if scheme == "ucx":  # refused before connecting: distributed would fail deep inside its comm layer
        import importlib.util

        if importlib.util.find_spec("ucp") is None:
            raise ConfigError(f"--scheduler {short(address)}: ucx:// needs the ucx-py package (ucp), which is not "
                              f"installed here; use tcp:// or tls://")
    match = re.fullmatch(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9._-]{0,252}))(?::([0-9]{1,5}))?", rest)
    if match is None:
        bad("not a host and a port")
    port = match.group(2)
    if port is None or not 1 <= int(port) <= 65535:
        bad(f"the port must be 1 to 65535, got {port or 'none'}")
    return address


@contextlib.contextmanager
def quiet_distributed_logs():
    """distributed's loggers silenced while a batch on a scheduler we connected to runs: its own
    lines (reconnect attempts, errors of a lost scheduler) would come before ours, which says what
    went wrong once (EnvironmentFailure). Restored after, for a caller's own use of distributed."""
    try:
        import distributed  # noqa: F401  (its loggers and their handlers exist once it is imported)
    except ImportError:  # connect_scheduler says so
        yield
        return

    # distributed's config gives its child loggers levels of their own and a handler on the parent:
    # each logger is disabled, and each handler filters, since a child's record reaches the
    # parent's handlers whatever the parent's level
    loggers = [logging.getLogger(name) for name in list(logging.Logger.manager.loggerDict)
               if name == "distributed" or name.startswith("distributed.")]
    handlers = {h for lg in loggers for h in lg.handlers}
    was = [lg.disabled for lg in loggers]
    drop = logging.Filter("visp-active: none")  # a name no record has: every record is dropped
    for lg in loggers:
        lg.disabled = True
    for h in handlers:
        h.addFilter(drop)
    try:
        yield
    finally:
        for lg, disabled in zip(loggers, was):
            lg.disabled = disabled
        for h in handlers:
            h.removeFilter(drop)


def connect_scheduler(address: str):
    """A distributed.Client of the scheduler at ``address`` (checked by check_scheduler_address):
    EnvironmentFailure (exit 3) naming it when it cannot be reached."""
    check_scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:
        from .._errors import EnvironmentFailure

        raise EnvironmentFailure(f"--scheduler {address}: the distributed package is not installed") from None
    from .._errors import EnvironmentFailure

    # the whole handshake bounded, not only the connection: a listener that accepts and never
    # answers would otherwise hold the batch past Client's own timeout
    outcome: dict = {}

    def connect() -> None:
        try:
            outcome["client"] = Client(address, timeout=CONNECT_TIMEOUT_S)
        except BaseException as err:  # whatever distributed raises at connect is the environment's
            outcome["error"] = err

    thread = threading.Thread(target=connect, name="visp-active-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT_S + HANDSHAKE_MARGIN_S)
    if thread.is_alive():
        raise EnvironmentFailure(f"--scheduler {address}: no Dask scheduler answered within "
                                 f"{CONNECT_TIMEOUT_S + HANDSHAKE_MARGIN_S:g} s (something listens there, and does "
                                 f"not speak Dask's protocol)")
    if "error" in outcome:
        err = outcome["error"]
        raise EnvironmentFailure(f"--scheduler {address}: cannot reach the Dask scheduler ({_one_line(err)})")
    return outcome["client"]


def _one_line(err: BaseException, width: int = 200) -> str:
    """An exception of distributed's as one short line (its own messages span pages)."""
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= width else text[: width - 3] + "..."


# A Dask task is a chunk of scenarios, sized from their measured time (docs/performance.md: with a
# task per scenario, Dask's own work took 20 to 30 % of two cores).
DASK_TASK_S = 0.5  # a chunk's target time: a task costs ~10 ms of CPU (scheduler, client, worker), 2 % of it
DASK_TAIL = 4  # scenarios not sent yet go in at least this many tasks per worker thread: the workers end together
DASK_QUEUED = 2  # tasks in flight per worker thread: the one it runs and the next, already on the worker
DASK_TIMINGS = 256  # the latest scenarios' times, whose median sizes the chunks (a worker's first, which loads
# ViSP's libraries, is not typical)
DASK_POLL_S = 0.005  # how often the batch looks for a finished task (a task is ~0.5 s: 1 % of its time at most)
MAX_DEATHS = 2  # a scenario run alone whose worker died under it this many times is recorded "worker_died"


def _run_chunk(text: str, indices: list[int], topic: str) -> tuple[list[dict], list[float]]:
    """A Dask task: the records of scenarios ``indices`` of the study ``text`` (canonical JSON) and
    the seconds each took. It first logs its start under ``topic`` on the scheduler and waits for
    the answer, so that a worker dying at once still leaves the start behind: from these the batch
    counts each task's attempts, which tells a scenario that kills its worker from one that was only
    queued on a worker that died."""
    from distributed import get_client, get_worker

    worker = get_worker()
    get_client().log_event(topic, {"key": worker.get_current_task(), "worker": worker.address})
    records, seconds = [], []
    for i in indices:
        start = time.perf_counter()
        records.append(run_scenario(text, i))
        seconds.append(time.perf_counter() - start)
    return records, seconds


class _DaskBatch:
    """Scenarios ``todo`` (``remaining`` of them) of ``spec`` on a Dask cluster: chunks in flight
    (DASK_QUEUED per worker thread), their records yielded as each chunk finishes. A task whose
    worker dies is run again by the scheduler (its distributed.scheduler.allowed-failures); once it
    gives up (KilledWorker), a chunk that had started is split and its scenarios run alone, one
    that never started is sent again, and a scenario alone that had MAX_DEATHS workers die under it
    is recorded with status "worker_died".

    ``stats`` gets "workers_lost" (workers that died under a task of this batch, or that left the
    cluster unannounced after running one) and "retried" (task attempts started again after their
    worker died, and tasks sent again in place of one the scheduler gave up on)."""

    def __init__(self, spec: StudySpec, text: str, todo: Iterable[int], remaining: int, client, stats: dict,
                 no_worker_timeout: float = NO_WORKER_TIMEOUT_S):
        import uuid
        from collections import Counter, deque

        self.spec, self.text, self.todo, self.unsent, self.client = spec, text, iter(todo), remaining, client
        self.stats = stats
        # one topic per batch: the scheduler keeps at most distributed.admin.low-level-log-length events of it
        self.topic = f"visp-active-{uuid.uuid4().hex}"
        self.keys = itertools.count()
        self.tasks: dict[str, tuple[Any, list[int]]] = {}  # in flight: key -> (future, scenarios)
        self.starts: dict[str, list[str]] = {}  # key -> the workers its attempts started on
        self.seen: set[str] = set()  # every worker an attempt started on
        self.lost: set[str] = set()
        self.again: deque[list[int]] = deque()  # chunks to send before new ones
        self.deaths: Counter[int] = Counter()  # scenario run alone -> attempts whose worker died under it
        self.timings: deque[float] = deque(maxlen=DASK_TIMINGS)
        self.no_worker_timeout = no_worker_timeout

    def _started(self, event) -> None:
        """In the client's event loop, before the task's result: an attempt began on a worker."""
        message = event[1]
        self.starts.setdefault(message["key"], []).append(message["worker"])
        self.seen.add(message["worker"])

    def _next_chunk(self, threads: int) -> list[int]:
        if self.again:
            return self.again.popleft()
        size = 1  # until a scenario's time is measured
        if self.timings:
            size = min(max(1, round(DASK_TASK_S / max(statistics.median(self.timings), 1e-6))),
                       math.ceil(self.unsent / (DASK_TAIL * threads)))
        chunk = list(itertools.islice(self.todo, max(1, size)))
        self.unsent -= len(chunk)
        return chunk

    def _fill(self, done) -> None:
        threads = max(1, sum(self.client.nthreads().values()))  # the cluster may grow or shrink
        while len(self.tasks) < DASK_QUEUED * threads:
            chunk = self._next_chunk(threads)
            if not chunk:
                return
            key = f"{self.topic}-{next(self.keys)}"
            future = self.client.submit(_run_chunk, self.text, chunk, self.topic, key=key)
            self.tasks[key] = (future, chunk)
            done.add(future)

    def _died_under(self, workers: list[str]) -> None:
        self.lost.update(workers)
        self.stats["workers_lost"] = len(self.lost)

    def _finished(self, future) -> list[dict]:
        """The records a finished task gives (none when its scenarios are sent again)."""
        from distributed import KilledWorker

        chunk = self.tasks.pop(future.key)[1]
        ran = self.starts.pop(future.key, [])
        self.stats["retried"] += max(0, len(ran) - 1)
        if future.status == "finished":
            records, seconds = future.result()
            self.timings.extend(seconds)
            self._died_under(ran[:-1])  # every attempt before the last
            return records
        if not isinstance(future.exception(), KilledWorker):
            future.result()  # the task's own error, raised as the local pool raises it
        self._died_under(ran)
        if len(chunk) > 1:  # split, to find the scenario that kills; or the same, if it never ran
            self.again.extend([[i] for i in chunk] if ran else [chunk])
            self.stats["retried"] += len(chunk) if ran else 1
            return []
        i = chunk[0]
        self.deaths[i] += len(ran)
        if self.deaths[i] < MAX_DEATHS:
            self.again.append(chunk)
            self.stats["retried"] += 1
            return []
        return [failed_record(self.spec, i, "worker_died",
                              f"scenario {i}, run alone, killed its Dask worker {self.deaths[i]} times (the worker "
                              f"died while running it); not run again")]

    def _count_gone(self) -> None:
        """Workers that ran a task of this batch and have left the cluster, without the scheduler
        retiring them, though none died under a task (killed between two): lost too."""
        for worker in self.seen - self.lost - set(self.client.nthreads()):
            retired = any(isinstance(m, dict) and m.get("action") == "remove-worker" and m.get("expected")
                          for _, m in self.client.get_events(worker))
            if not retired:
                self._died_under([worker])

    def __iter__(self) -> Iterator[dict]:
        from distributed import as_completed

        from concurrent.futures import CancelledError

        from .._errors import EnvironmentFailure

        self.stats.update(workers_lost=0, retried=0)
        try:
            self.client.subscribe_topic(self.topic, self._started)
            done = as_completed()
            self._fill(done)
            seen_worker = checked = time.monotonic()
            while not done.is_empty():
                if not done.has_ready():  # polled: a cluster without workers is noticed, not waited on forever
                    time.sleep(DASK_POLL_S)
                    now = time.monotonic()
                    if now - checked >= 1:
                        checked = now
                        if self.client.nthreads():
                            seen_worker = now
                        elif now - seen_worker > self.no_worker_timeout:
                            raise EnvironmentFailure(
                                f"the Dask cluster has had no worker for {self.no_worker_timeout:g} s "
                                f"(--no-worker-timeout); the journal holds every scenario done: run again to resume")
                    continue
                for future in done.next_batch(block=False):
                    records = self._finished(future)
                    self._fill(done)  # before the records are journaled: the workers are not kept waiting
                    yield from records
            self._count_gone()
        except (OSError, TimeoutError, CancelledError) as err:  # the cluster's, not a scenario's: exit 3
            reason = re.search(r"reason: ([\w-]+)", str(err)) if isinstance(err, CancelledError) else None
            what = f"its tasks were cancelled: {reason.group(1)}" if reason else _one_line(err)
            raise EnvironmentFailure(f"the Dask scheduler was lost mid-batch ({what}); the journal holds "
                                     f"every scenario done: run again to resume") from None
        finally:
            try:
                self.client.unsubscribe_topic(self.topic)
                if self.tasks:  # interrupted, or a task failed: the rest is not wanted
                    self.client.cancel([f for f, _ in self.tasks.values()])
            except (OSError, TimeoutError, CancelledError):  # the scheduler is gone: nothing to cancel there
                pass


def _bounded(pool: ProcessPoolExecutor, text: str, todo: Iterable[int], width: int) -> Iterator[dict]:
    """The scenarios ``todo`` of the study ``text`` on the local pool, at most ``width`` in flight;
    yields records as they finish."""
    todo = iter(todo)
    pending = {pool.submit(run_scenario, text, i) for i in itertools.islice(todo, width)}
    while pending:
        finished = wait(pending, return_when=FIRST_COMPLETED).done
        pending -= finished
        for future in finished:
            yield future.result()
        pending |= {pool.submit(run_scenario, text, i) for i in itertools.islice(todo, len(finished))}
