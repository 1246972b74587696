"""Resuming a sweep (``afsmc sweep FILE --resume OUT``): what OUT was started from, and which
of its rows are already on disk.

A sweep writes ``sweep.json`` beside its first row: the validated sweep file, the base
scenarios it read and the columns of results.csv. ``--resume OUT`` refuses, naming the first
field that differs, a sweep file or base that changed since; else it keeps every complete row
of OUT/results.csv (a row cut short by a kill is dropped, its sample run again) and runs only
the samples that have none. Rows are written as text and read back as the same text, so the
final results.csv is the one an uninterrupted run writes (but for ``wall_s``).
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, overload

from afsmc.errors import UserError
from afsmc.sweep.file import Sample, SweepSpec

__all__ = ["MANIFEST", "Pick", "check_manifest", "done_rows", "manifest", "write_manifest"]

MANIFEST = "sweep.json"


def manifest(spec: SweepSpec, bases: dict[str, dict[str, Any]], columns: list[str],
             total: int) -> dict[str, Any]:
    """What a sweep's rows depend on, as plain JSON."""
    return {"sweep": spec.model_dump(mode="json"), "bases": bases, "columns": columns,
            "total": total}


def write_manifest(out: Path, data: dict[str, Any]) -> None:
    """``sweep.json`` written whole or not at all."""
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / (MANIFEST + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n", encoding="utf-8")
    os.replace(tmp, out / MANIFEST)


def _short(v: Any) -> str:
    text = json.dumps(v, default=str, sort_keys=True)
    return text if len(text) <= 40 else text[:37] + "..."


def check_manifest(out: Path, data: dict[str, Any]) -> None:
    """Refuse (UserError, one line) to resume OUT unless it was started from ``data``."""
    path = out / MANIFEST
    if not path.is_file():
        raise UserError(f"--resume {out}: no {MANIFEST} there (not the output of a sweep that "
                        "wrote a row)")
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UserError(f"--resume {out}: {MANIFEST} unreadable ({exc})") from None
    new = json.loads(json.dumps(data, default=str))  # the same JSON types as read back
    sweep_old, sweep_new = old.get("sweep", {}), new["sweep"]
    for key in sorted(set(sweep_old) | set(sweep_new)):
        if sweep_old.get(key) != sweep_new.get(key):
            raise UserError(f"--resume {out}: the sweep file's {key} changed since it was "
                            f"started ({_short(sweep_old.get(key))} -> "
                            f"{_short(sweep_new.get(key))}): run it afresh with --out")
    for base in sorted(set(old.get("bases", {})) | set(new["bases"])):
        if old.get("bases", {}).get(base) != new["bases"].get(base):
            raise UserError(f"--resume {out}: base {base} changed since the sweep was started: "
                            "run it afresh with --out")
    for key in ("columns", "total"):
        if old.get(key) != new[key]:
            raise UserError(f"--resume {out}: the sweep's {key} changed since it was started "
                            "(another version of afsmc?): run it afresh with --out")


def done_rows(path: Path, columns: list[str], total: int) -> set[int]:
    """The run ids of the complete rows of results.csv at ``path``; the file is cut back to
    them (a last line a kill left half-written, a repeated or malformed row: dropped)."""
    if not path.is_file():
        return set()
    with path.open(newline="", encoding="utf-8") as f:
        parts = f.read().split("\n")  # a row is one line (``output.CsvRows``)
    lines = [p + "\n" for p in parts[:-1]]  # the last: "" or a line cut short by a kill
    if not lines or next(csv.reader([lines[0]]), []) != columns:
        raise UserError(f"--resume: {path}: not this sweep's results.csv (its header differs)")
    keep, done = [lines[0]], set()
    for line in lines[1:]:
        cells = next(csv.reader([line]), [])
        try:
            run_id = int(cells[0])
        except (ValueError, IndexError):
            continue
        if len(cells) != len(columns) or run_id in done or not 0 <= run_id < total:
            continue
        done.add(run_id)
        keep.append(line)
    if len(keep) != len(lines) or parts[-1]:
        tmp = path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="", encoding="utf-8") as f:
            f.write("".join(keep))
        os.replace(tmp, path)
    return done


class Pick(Sequence[Sample]):
    """The samples of ``samples`` whose run ids are not in ``done``, in order, built lazily."""

    def __init__(self, samples: Sequence[Sample], done: set[int]) -> None:
        self._samples = samples
        self._ids = [i for i in range(len(samples)) if i not in done]

    def __len__(self) -> int:
        return len(self._ids)

    @overload
    def __getitem__(self, i: int) -> Sample: ...

    @overload
    def __getitem__(self, i: slice) -> list[Sample]: ...

    def __getitem__(self, i: int | slice) -> Sample | list[Sample]:
        if isinstance(i, slice):
            return [self._samples[j] for j in self._ids[i]]
        return self._samples[self._ids[i]]
