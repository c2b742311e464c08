"""A ``dask worker --preload`` of tests/python/test_dask.py: the worker process kills itself
(SIGKILL, as a crash in the C++ would end it) each time it starts scenario
$VISP_ACTIVE_TEST_KILL_SCENARIO of a study. Only these tests load it: nothing in visp_active
reads that variable."""
import os
import signal

from visp_active.studies import runners

KILL = int(os.environ["VISP_ACTIVE_TEST_KILL_SCENARIO"])
# the worker may run this file more than once in one namespace: wrap the original, never the wrapper
_run_scenario = getattr(runners.run_scenario, "__wrapped__", runners.run_scenario)


def _killing(spec, index):
    if index == KILL:
        os.kill(os.getpid(), signal.SIGKILL)
    return _run_scenario(spec, index)


_killing.__wrapped__ = _run_scenario
runners.run_scenario = _killing
