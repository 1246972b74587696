"""A file written as results arrive: created (its folder too) with the first line, flushed
after each line and synced to the disk at least once a second, so a kill or a lost machine
keeps every line written more than a second before (a sweep's rows, a study's runs)."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

__all__ = ["SyncedFile"]


class SyncedFile:
    """The file at ``path``; ``open_for_lines(mode)`` opens it once, ``written()`` after each
    line flushes it and syncs it when the last sync is ``SYNC_S`` old, ``close()`` syncs."""

    SYNC_S = 1.0

    def __init__(self, path: Path) -> None:
        self.path = path
        self._f: Any = None
        self._synced = 0.0

    def open_for_lines(self, mode: str) -> Any:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = self.path.open(mode, newline="", encoding="utf-8")
        return self._f

    def written(self) -> None:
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
