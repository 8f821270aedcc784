"""A one-line progress report on stderr: cases done / failed / remaining, rate and time to go.

On a terminal the line is redrawn in place; otherwise (a log file, CI) a line is printed at most
every `interval` seconds, and always at the end.
"""
from __future__ import annotations

import sys
import time
from typing import TextIO


def _clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    """Counts of this run's cases; `skipped` were finished by an earlier run."""

    def __init__(self, total: int, skipped: int, stream: TextIO | None = None, interval: float = 10.0,
                 enabled: bool = True) -> None:
        self.total, self.skipped = total, skipped
        self.ok = self.failed = self.errors = 0
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.interval, self.enabled = interval, enabled
        self.start = time.monotonic()
        self._shown = -float("inf")

    @property
    def done(self) -> int:
        return self.ok + self.failed

    def update(self, status: str) -> None:
        """Count one finished case: "ok", "failed" (a row with its message) or "error" (not stored)."""
        if status == "ok":
            self.ok += 1
        elif status == "failed":
            self.failed += 1
        else:
            self.errors += 1
        self.show()

    def line(self) -> str:
        elapsed = time.monotonic() - self.start
        finished = self.done + self.errors
        remaining = self.total - self.skipped - finished
        rate = finished / elapsed if elapsed > 0 else 0.0
        eta = _clock(remaining / rate) if rate > 0 else "?"
        text = (f"sweep: {self.skipped + self.done}/{self.total} done ({self.failed} failed"
                f"{f', {self.errors} errors' if self.errors else ''}), {remaining} to go, "
                f"{rate * 3600:.0f} cases/h, {eta} left")
        if self.skipped:
            text += f" [{self.skipped} from an earlier run]"
        return text

    def show(self, final: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K" + ("\n" if final else ""))
        elif final or now - self._shown >= self.interval:
            self.stream.write(self.line() + "\n")
        else:
            return
        self._shown = now
        self.stream.flush()
