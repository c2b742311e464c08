"""Studies over populations of scenarios: a spec, a parallel and resumable batch, a results table.

A study spec (TOML, or the same as a dict) draws scenarios around data/paper.toml::

    [study]
    scenarios = 1000          # random draws
    seed = 7
    mode = "geometric"        # or "image"
    cases = [1, 2, 3, 4]
    [base]                    # any key of data/paper.toml, dotted, for every scenario
    "simulation.duration" = 12.0
    [vary]                    # a distribution over any key of data/paper.toml
    "poses.initial" = { low = [-0.05, -0.05, 0.55, -20, -20, -45], high = [0.05, 0.05, 0.8, 20, 20, 45] }
    "observer.chi_hat0" = { values = [0.5, 1.0, 2.0] }    # uniform choice
    "faults.noise_sigma" = { grid = [0.0, 0.5, 1.0] }     # a grid axis, crossed with the draws

The study has ``scenarios`` times the product of the grid lengths scenarios. Scenario i is draw
i // G of the grid combination i % G (G the number of combinations); the draw's random values come
from numpy's generator seeded with (seed, draw), so any scenario can be run again alone.

>>> study = Study.from_spec("data/batch-example.toml").run(workers=2)
>>> study.results          # pandas DataFrame, one row per scenario and case
>>> study.plot_summary("summary.png", by="observer.chi_hat0")

The layers below: visp_active.studies (the spec, the journal, the runners, the table) and
visp_active.analysis (the summary, the claims, compare), which reads the records.
"""
from __future__ import annotations

import time
from pathlib import Path

from ._progress import ProgressBar
from .studies.journal import failed, open_study_dir, write_series
from .studies.runners import NO_WORKER_TIMEOUT_S, connect_scheduler, execute, quiet_distributed_logs
from .studies.spec import StudySpec
from .studies.table import results_frame

__all__ = ["Study", "StudySpec"]


class Study:
    """A population of scenarios run in parallel (a local process pool, or a Dask cluster), with
    its results as a pandas DataFrame; with ``out``, resumable from DIR/runs.jsonl."""

    def __init__(self, spec: StudySpec):
        self.spec = spec
        self.records: dict[int, dict] = {}
        #: of the last run(): scenarios found done (resumed), scenarios run, seconds running them; on
        #: a Dask cluster also the workers lost and the tasks retried (studies.runners)
        self.last_run = {"found": 0, "ran": 0, "seconds": 0.0, "workers_lost": 0, "retried": 0}

    @classmethod
    def from_spec(cls, spec: str | Path | dict) -> "Study":
        """From a TOML file or a dict of the same tables; ConfigError names the key when it is wrong."""
        return cls(StudySpec.from_dict(spec) if isinstance(spec, dict) else StudySpec.from_file(spec))

    def run(self, out: str | Path | None = None, workers: int | None = None, client=None,
            progress: bool | None = None, no_worker_timeout: float = NO_WORKER_TIMEOUT_S) -> "Study":
        """Runs every scenario not done yet.

        ``out``: a folder for runs.jsonl (appended as scenarios finish, resumed on the next call,
        refused if it holds another spec), series/, and the summary files (summary.write_summary).
        ``workers``: processes of the local pool (default: the cores; 1 runs here, in this process).
        ``client``: a ``distributed.Client`` (or a scheduler address, "tcp://host:port") to run on
        a Dask cluster instead, in chunks of scenarios; ``last_run`` then counts the workers lost and
        the tasks retried, and a scenario that kills its worker is recorded "worker_died"
        (studies.runners); a cluster without a worker for ``no_worker_timeout`` s, or a scheduler
        lost mid-batch, ends it (EnvironmentFailure, exit 3) with the journal whole.
        ``progress``: tqdm bar (default: when stderr is a terminal).
        """
        if isinstance(client, str):  # distributed's own log lines kept off the console: what went wrong is our one line
            with quiet_distributed_logs():
                return self._run(out, workers, client, progress, no_worker_timeout)
        return self._run(out, workers, client, progress, no_worker_timeout)

    def _run(self, out, workers, client, progress, no_worker_timeout) -> "Study":
        own_client = None
        if isinstance(client, str):  # checked (2) and reached (3) before the folder is touched
            own_client = client = connect_scheduler(client)
        try:
            journal = open_study_dir(Path(out), self.spec) if out is not None else None
        except BaseException:
            if own_client is not None:
                own_client.close()
            raise
        try:
            done = dict(journal.records) if journal else dict(self.records)
            todo = (i for i in range(self.spec.total) if i not in done)  # lazily: a study may be large
            remaining = self.spec.total - len(done)
            failures = sum(failed(r) for r in done.values())
            bar = ProgressBar(total=self.spec.total, initial=len(done), desc="scenarios", unit="scenario",
                              disable=None if progress is None else not progress)
            bar.set_postfix(failed=failures)
            inherited = (journal.fd, journal.lock.fileno()) if journal else ()
            self.last_run = {"found": len(done), "ran": 0, "seconds": 0.0, "workers_lost": 0, "retried": 0}
            start = time.perf_counter()
            for record in execute(self.spec, todo, remaining, workers, client, inherited, self.last_run,
                                  no_worker_timeout):
                series = record.pop("series", None)
                if journal:
                    if series is not None:
                        write_series(Path(out), record["scenario"], series)
                    journal.append(record)
                done[record["scenario"]] = record
                self.last_run["ran"] += 1
                self.last_run["seconds"] = time.perf_counter() - start
                failures += failed(record)
                bar.update()
                bar.set_postfix(failed=failures)
            bar.close()
            self.records = done
        finally:
            if journal:
                journal.close()
            if own_client is not None:
                own_client.close()
        if out is not None:
            from .analysis.summary import write_summary

            write_summary(Path(out), self.spec, self.records)
        return self

    @property
    def results(self):
        """One row per scenario and case: scenario, case, name, the varied settings (vectors as one
        column per component) and the metrics."""
        return results_frame(self.spec, self.records)

    def summary(self, claims: bool = False) -> dict:
        """The summary.json document (summary.summarize), with the claims (summary.study_claims)
        when ``claims``."""
        from .analysis.summary import study_claims, summarize

        return summarize(self.spec, self.records, claims=study_claims(self.spec, self.records) if claims else None)

    def claims(self) -> dict:
        """Each claim of visp_active.sweep.CLAIMS over the scenarios done (summary.study_claims)."""
        from .analysis.summary import study_claims

        return study_claims(self.spec, self.records)

    def plot_summary(self, path: str | Path | None = None, by: str | None = None):
        """ECDFs of t_nu_1pct and of z_final and the success rates, per case or, with ``by`` (a
        varied key; a vector's component as "poses.initial[2]"), per value or quartile of it
        (summary.plot_summary); returns the Figure."""
        from .analysis.summary import plot_summary

        return plot_summary(self.results, self.spec, path, by=by)

    def compare(self, other: "Study"):
        """``other`` (B) against this study (A) over the scenarios done in both, matched scenario
        by scenario: a visp_active.analysis.compare.Comparison (ConfigError when their draws differ)."""
        from .analysis.compare import Comparison

        return Comparison(self, other)
