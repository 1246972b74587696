"""Metrics of runs computed from their logs alone (``afsmc compare``)."""

from __future__ import annotations

from pathlib import Path

from afsmc import metrics
from afsmc.log import LogData, read
from afsmc.tables import text_table

__all__ = ["COLUMNS", "compare_logs", "format_comparison"]

COLUMNS = [
    ("log", None), ("controller", None), ("status", None),
    ("max|e_x| (m)", "max_abs_e_x"), ("max|e_y| (m)", "max_abs_e_y"),
    ("rms e_x (m)", "rms_e_x"), ("rms e_y (m)", "rms_e_y"),
    ("max|tau1| (Nm)", "max_abs_tau_1"), ("max|tau2| (Nm)", "max_abs_tau_2"),
    ("C_1 (Nm/step)", "chattering_1"), ("C_2 (Nm/step)", "chattering_2"),
    ("effort (N2m2s)", "effort_total"),
]


def row_of(name: str, data: LogData) -> dict[str, object]:
    r = data.result
    every = int(r.info.get("every", 1))  # type: ignore[call-overload]
    m = metrics.summary(r.t, r.e, r.tau, r.dt, every=every) if r.steps else {}
    m["effort_total"] = (float(metrics.control_effort(r.tau, r.dt).sum()) if r.steps
                         else float("nan"))  # every joint's
    return {"log": name, "controller": r.controller, "status": r.status, "every": every, **m}


def compare_logs(paths: list[Path]) -> list[tuple[dict[str, object], LogData]]:
    """(metrics row, log data) per log; errors after the second half of each run."""
    out = []
    for p in paths:
        data = read(p)
        out.append((row_of(Path(p).stem, data), data))
    return out


#: shown when a compared log has them (an arm from an MJCF: a third axis, the Euclidean error;
#: a pose or pointing task: the largest orientation error)
ARM_COLUMNS = [("max|e_z| (m)", "max_abs_e_z"), ("max|e| (m)", "max_e"),
               ("max|e_o| (rad)", "max_e_o")]  # a pose's or a pointed axis's orientation


def _joint_columns(rows: list[dict[str, object]]) -> list[tuple[str, str]]:
    """max |tau_j| and C_j of every joint beyond the second that a compared log has."""
    j, out = 3, []
    while any(f"max_abs_tau_{j}" in row for row in rows):
        out += [(f"max|tau{j}| (Nm)", f"max_abs_tau_{j}"), (f"C_{j} (Nm/step)", f"chattering_{j}")]
        j += 1
    return sorted(out, key=lambda c: c[1].startswith("chattering"))


def format_comparison(rows: list[dict[str, object]]) -> str:
    extra = [c for c in ARM_COLUMNS if any(c[1] in row for row in rows)]
    rms_z = [("rms e_z (m)", "rms_e_z")] if any("rms_e_z" in row for row in rows) else []
    joints = _joint_columns(rows)
    taus = [c for c in joints if c[1].startswith("max_abs")]
    chats = [c for c in joints if c[1].startswith("chattering")]
    columns = (COLUMNS[:5] + extra + COLUMNS[5:7] + rms_z + COLUMNS[7:9] + taus
               + COLUMNS[9:11] + chats + COLUMNS[11:])
    header = [c for c, _ in columns]
    body = [[row.get(key or c, float("nan")) for c, key in columns] for row in rows]
    notes = ["errors and the chattering index C_j = mean |tau_j[k+1] - tau_j[k]| per control "
             "step over the second half of each run (after the transient); peak torque and "
             "effort over the whole run"]
    thinned = [f"{row['log']} (log.every = {row['every']})" for row in rows
               if int(row.get("every", 1)) > 1]  # type: ignore[call-overload]
    if thinned:
        notes.append("no C_j for a log that kept only every k-th step: " + ", ".join(thinned))
    return text_table(header, body) + "\n" + "\n".join(notes)
