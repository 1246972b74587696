"""A study's runs on disk as they finish: one JSON line per finished run (its label, values
and metrics row), flushed as it is written and synced at least once a second, so a Ctrl-C, a
kill or a lost machine keeps every trial that had finished (``StudyRunner(journal=...)``)."""

from __future__ import annotations

import json
import math
from typing import Any

from afsmc.sweep.synced import SyncedFile

__all__ = ["Journal"]


def _plain(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)  # JSON has no NaN or inf
    return v


class Journal(SyncedFile):
    """Writes rows to ``path`` (created afresh with the first row, its folder too)."""

    def add(self, label: str, row: dict[str, Any]) -> None:
        if self._f is None:
            self.open_for_lines("w")  # one study run's runs
        record = {"study": label, **{k: _plain(v) for k, v in row.items()}}
        self._f.write(json.dumps(record, default=str) + "\n")
        self.written()
