"""Outputs of a sweep: results.csv (and .parquet with pyarrow), summary.md, plots."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afsmc.sweep.execute import METRIC_COLUMNS, row_error
from afsmc.sweep.synced import SyncedFile
from afsmc.tables import markdown_table

__all__ = ["CsvRows", "columns_for", "sort_rows", "summarize", "write_outputs"]


def columns_for(varied: Sequence[str], metrics: Sequence[str] = METRIC_COLUMNS) -> list[str]:
    """results.csv's columns; ``metrics``: ``execute.metric_columns`` of the samples (an arm
    from an MJCF adds its third axis and joints)."""
    return ["run_id", "base", *varied, "controller", "status", *metrics, "wall_s", "message"]


class CsvRows(SyncedFile):
    """results.csv written row by row as runs finish, so an interrupted or killed sweep keeps
    them: each row one line (a cell's line breaks become spaces), flushed as it is written
    and synced to the disk at least once a second (``SyncedFile``). The file is created with
    the first row (a sweep that cannot start writes nothing; ``on_create`` runs then, e.g. to
    write the manifest); ``append``: add to the rows already there (a resumed sweep)."""

    def __init__(self, path: Path, columns: list[str], *, append: bool = False,
                 on_create: Callable[[], None] | None = None) -> None:
        super().__init__(path)
        self.columns = columns
        self.append = append and path.is_file()
        self.on_create = on_create
        self._w: Any = None

    def add(self, row: dict[str, Any]) -> None:
        if self._f is None:
            if self.on_create is not None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.on_create()
            self._w = csv.DictWriter(self.open_for_lines("a" if self.append else "w"),
                                     fieldnames=self.columns, extrasaction="ignore")
            if not self.append:
                self._w.writeheader()
        self._w.writerow({k: _one_line(v) for k, v in row.items()})
        self.written()


def _one_line(v: Any) -> Any:
    return v.replace("\r", " ").replace("\n", " ") if isinstance(v, str) else v


#: results.csv's columns that are text whatever they read like
_TEXT = frozenset({"base", "controller", "status", "message"})


def _cell(text: str) -> Any:
    """A results.csv cell read back: an int, a float, or the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def sort_rows(path: Path, keep: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """results.csv put in run-id order (written whole, then moved over the file: a kill
    leaves the rows as they were); returns its rows, each cell read back (``_cell``), only
    the columns ``keep`` (None: all)."""
    with path.open(newline="", encoding="utf-8") as f:
        lines = f.read().split("\n")[:-1]  # one row a line (``CsvRows``)
    header, body = lines[0], lines[1:]
    body.sort(key=lambda line: int(line.split(",", 1)[0]))
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="", encoding="utf-8") as f:
        f.write("".join(line + "\n" for line in [header, *body]))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    columns = next(csv.reader([header]))
    wanted = set(columns if keep is None else keep)
    return [{c: v if c in _TEXT else _cell(v) for c, v in zip(columns, cells, strict=True)
             if c in wanted and (v != "" or c == "message")} for cells in csv.reader(body)]


def _finite(values) -> np.ndarray:
    arr = np.asarray([v for v in values if isinstance(v, (int, float)) and math.isfinite(v)])
    return arr


def summarize(rows: list[dict[str, Any]], *, title: str, interrupted: bool, total: int,
              throughput: float, workers: str) -> str:
    """summary.md: success rate and error percentiles per controller (and base)."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(str(r.get("controller", "")), []).append(r)
    body = []
    for name, rs in sorted(groups.items()):
        ok = [r for r in rs if r["status"] == "ok"]
        err = _finite(row_error(r) for r in ok)
        pct = ([*np.percentile(err, [50, 90, 99]).tolist(), float(err.max())] if len(err)
               else [math.nan] * 4)
        body.append([name, len(rs), f"{100 * len(ok) / len(rs):.1f} %", *pct])
    lines = [f"# Sweep {title}", "",
             f"{len(rows)} of {total} runs finished" + (" (interrupted)" if interrupted else "")
             + f"; {throughput:.1f} runs per minute on {workers}.", "",
             "Percentiles over the runs that ended ok of max |e| = max(max |e_x|, max |e_y|"
             + (", max |e_z|" if any("max_abs_e_z" in r for r in rows) else "")
             + "), the largest tracking error over the second half of each run (m).", "",
             markdown_table(["controller", "runs", "success", "p50 (m)", "p90 (m)", "p99 (m)",
                             "max (m)"],
                            body), ""]
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        lines += ["## Runs that did not end ok", "",
                  markdown_table(["run_id", "controller", "status", "message"],
                                 [[r["run_id"], r.get("controller", ""), r["status"],
                                   str(r.get("message", ""))[:120]] for r in bad[:50]]), ""]
    return "\n".join(lines)


def write_outputs(out: Path, rows: list[dict[str, Any]], columns: list[str], varied: list[str],
                  summary: str, *, rows_written: bool = False) -> list[Path]:
    """Final, sorted results.csv (+ parquet), summary.md and one plot per varied field;
    ``rows_written``: results.csv is already on disk, sorted (``sort_rows``)."""
    written = []
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.csv"
    if not rows_written:
        with path.open("w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
    written.append(path)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq

        if rows_written:  # from the file: ``rows`` may hold only the summary's columns
            from pyarrow import csv as pa_csv

            table = pa_csv.read_csv(path)
        else:
            table = pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows])
        pq.write_table(table, out / "results.parquet")
        written.append(out / "results.parquet")
    except (ImportError, ValueError, TypeError):  # no pyarrow, or a column of mixed kinds
        pass
    (out / "summary.md").write_text(summary, encoding="utf-8")
    written.append(out / "summary.md")
    written += _plots(out, rows, varied)
    return written


def _plots(out: Path, rows: list[dict[str, Any]], varied: list[str]) -> list[Path]:
    from afsmc.view.plots import field_label, plt, save

    paths = []
    numeric = [k for k in varied if all(isinstance(r.get(k), (int, float)) and
                                        not isinstance(r.get(k), bool) for r in rows)]
    for key in numeric:
        fig, ax = plt.subplots(figsize=(5.5, 3.8))
        by: dict[str, list[dict[str, Any]]] = {}
        for r in rows:
            if r["status"] == "ok":
                by.setdefault(str(r.get("controller")), []).append(r)
        for name, rs in sorted(by.items()):
            ax.scatter([r[key] for r in rs],
                       [row_error(r) for r in rs], s=10, label=name)
        ax.set_yscale("log")
        ax.set_xlabel(field_label(key))
        ax.set_ylabel("max |e| after the transient (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        paths.append(save(fig, out / f"error_vs_{key.replace('.', '_')}.png"))
    return paths
