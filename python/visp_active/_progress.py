"""A minimal progress bar on stderr (no dependency): shown when stderr is a terminal or when asked."""
from __future__ import annotations

import sys
import time


class ProgressBar:
    def __init__(self, total: int, label: str, enabled: bool | None = None, stream=None):
        self.total, self.label = max(total, 1), label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.start = time.perf_counter()
        self._last = -1

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        percent = int(100 * done / self.total)
        if percent == self._last:
            return
        self._last = percent
        filled = percent * 30 // 100
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {percent:3d}% {elapsed:6.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.update(self.total)
            self.stream.write("\n")
            self.stream.flush()
