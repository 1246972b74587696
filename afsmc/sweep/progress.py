"""A long sweep's progress: one line on a terminal, rewritten as rows arrive (quiet when the
output is not a terminal): done / total, runs per second, time left, runs not ok so far."""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["Progress", "format_duration"]


def format_duration(seconds: float) -> str:
    """``1 h 02 min``, ``3 min 05 s``, ``42 s``; ``?`` before there is a rate."""
    if seconds != seconds or seconds == float("inf"):
        return "?"
    s = round(seconds)
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    if s >= 60:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s} s"


class Progress:
    """``update(row, done, total)`` per finished row (``run_sweep``'s ``on_row``); ``done``
    counts this session's rows, ``already`` the rows a resumed sweep found on disk."""

    EVERY_S = 0.25  # the line is rewritten at most this often

    def __init__(self, *, already: int = 0, stream: TextIO | None = None,
                 enabled: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.already, self.failed = already, 0
        self.t0 = time.perf_counter()
        self._shown, self._width = 0.0, 0

    def line(self, done: int, total: int) -> str:
        elapsed = time.perf_counter() - self.t0
        rate = done / elapsed if elapsed > 0 and done else float("nan")
        left = (total - done) / rate if rate == rate and rate > 0 else float("nan")
        return (f"  {self.already + done}/{self.already + total} runs, {rate:.1f} runs/s, "
                f"{format_duration(left)} left, {self.failed} not ok")

    def update(self, row: dict[str, Any], done: int, total: int) -> None:
        if row.get("status") != "ok":
            self.failed += 1
        now = time.perf_counter()
        if not self.enabled or (now - self._shown < self.EVERY_S and done < total):
            return
        self._shown = now
        text = self.line(done, total)
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._width = len(text)

    def close(self) -> None:
        if self.enabled and self._width:
            self.stream.write("\n")
            self.stream.flush()
