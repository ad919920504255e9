"""A one-line progress bar for long runs, shown only on a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """``update(done)`` redraws at most 10 times a second; ``close()`` ends the line."""

    def __init__(self, total: float, unit: str = "s", stream: TextIO | None = None,
                 enabled: bool | None = None) -> None:
        self.total = total
        self.unit = unit
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._start = time.monotonic()
        self._last = 0.0

    def update(self, done: float) -> None:
        """Show ``done`` of ``total`` and the speed relative to wall time."""
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < 0.1 and done < self.total:
            return
        self._last = now
        frac = min(done / self.total, 1.0) if self.total > 0 else 1.0
        bar = "#" * int(30 * frac)
        elapsed = max(now - self._start, 1e-9)
        self.stream.write(f"\r[{bar:<30}] {100 * frac:5.1f}%  {done:.1f}/{self.total:.1f} "
                          f"{self.unit}  {done / elapsed:7.0f}x real time")
        self.stream.flush()

    def close(self) -> None:
        """Finish the line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
