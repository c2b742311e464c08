"""The progress bars: tqdm's, quiet when not on a terminal, without tqdm's monitor thread."""
from __future__ import annotations

from tqdm.auto import tqdm


class ProgressBar(tqdm):
    """tqdm without its monitor thread, which outlives the bar: every bar here is updated as its
    work advances anyway, and a process left with no thread of ours can start a study's workers
    by fork (see study._pool)."""

    monitor_interval = 0
