"""Metrics of runs computed from their logs alone (``afsmc compare``)."""

from __future__ import annotations

from pathlib import Path

from afsmc.log import LogData, read
from afsmc.study import metrics
from afsmc.tables import text_table

__all__ = ["COLUMNS", "compare_logs", "format_comparison"]

COLUMNS = [
    ("log", None), ("controller", None), ("status", None),
    ("max|e_x| (m)", "max_abs_e_x"), ("max|e_y| (m)", "max_abs_e_y"),
    ("rms e_x (m)", "rms_e_x"), ("rms e_y (m)", "rms_e_y"),
    ("max|tau1| (Nm)", "max_abs_tau_1"), ("max|tau2| (Nm)", "max_abs_tau_2"),
    ("chatter (Nm/step)", "chattering"), ("effort (N2m2s)", "effort_total"),
]


def row_of(name: str, data: LogData) -> dict[str, object]:
    r = data.result
    m = metrics.summary(r.t, r.e, r.tau, r.dt) if r.steps else {}
    m["effort_total"] = m.get("effort_1", float("nan")) + m.get("effort_2", float("nan"))
    return {"log": name, "controller": r.controller, "status": r.status, **m}


def compare_logs(paths: list[Path]) -> list[tuple[dict[str, object], LogData]]:
    """(metrics row, log data) per log; errors after the second half of each run."""
    out = []
    for p in paths:
        data = read(p)
        out.append((row_of(Path(p).stem, data), data))
    return out


def format_comparison(rows: list[dict[str, object]]) -> str:
    header = [c for c, _ in COLUMNS]
    body = [[row.get(key or c, float("nan")) for c, key in COLUMNS] for row in rows]
    return text_table(header, body) + (
        "\nerrors and chattering over the second half of each run (after the transient); "
        "peak torque and effort over the whole run")
