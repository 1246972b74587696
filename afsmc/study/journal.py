"""A study's runs on disk as they finish: one JSON line per finished run (its label, values
and metrics row), flushed as it is written and synced at least once a second, so a Ctrl-C, a
kill or a lost machine keeps every trial that had finished (``StudyRunner(journal=...)``)."""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any

__all__ = ["Journal"]


def _plain(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)  # JSON has no NaN or inf
    return v


class Journal:
    """Writes rows to ``path`` (created afresh with the first row, its folder too)."""

    SYNC_S = 1.0

    def __init__(self, path: Path) -> None:
        self.path = path
        self._f: Any = None
        self._synced = 0.0

    def add(self, label: str, row: dict[str, Any]) -> None:
        if self._f is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._f = self.path.open("w", encoding="utf-8")  # one study run's runs
        record = {"study": label, **{k: _plain(v) for k, v in row.items()}}
        self._f.write(json.dumps(record, default=str) + "\n")
        self._f.flush()
        now = time.monotonic()
        if now - self._synced >= self.SYNC_S:
            os.fsync(self._f.fileno())
            self._synced = now

    def close(self) -> None:
        if self._f is not None:
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()
            self._f = None
