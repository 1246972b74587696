"""The attached scenario rerun on the analytic plant, compared at the logged times (checks
``trajectory_*``, of kind "dynamic").

The rerun records every control step; a log keeps every ``log.every``-th one (rows 0, every,
2 every, ...), so logged row i is compared with rerun step i * every. The rerun's times at those
steps must equal the logged times (a log with rows missing, extra or shifted fails
``trajectory_t``); then joint angles, tool point and applied torques must agree.
"""

from __future__ import annotations

import numpy as np

from afsmc.check.checks import Check
from afsmc.check.tolerances import TOLERANCES
from afsmc.sim.result import RunResult

__all__ = ["RERUN_CHECKS", "rerun_checks", "rerun_skipped"]

RERUN_CHECKS = {
    "trajectory_t": "logged times vs the analytic rerun's (s)",
    "trajectory_q": "analytic rerun vs log at the logged times: q (rad)",
    "trajectory_tip": "analytic rerun vs log at the logged times: tool point x (m)",
    "trajectory_tau": "analytic rerun vs log at the logged times: tau (N m)",
}


def rerun_skipped(why: str) -> list[Check]:
    return [Check.skipped(name, "dynamic", TOLERANCES[name], why, detail)
            for name, detail in RERUN_CHECKS.items()]


def rerun_checks(r: RunResult, rerun: RunResult, *, every: int) -> tuple[list[Check], list[str]]:
    """The four checks of a log ``r`` (thinned by ``every``) against its full-rate ``rerun``."""
    notes: list[str] = []
    steps = np.arange(r.steps) * every
    expected_rows = -(-rerun.steps // every)  # ceil: rows 0, every, ... below rerun.steps
    inside = steps < rerun.steps
    rows, at = np.flatnonzero(inside), steps[inside]
    if r.steps != expected_rows:
        notes.append(f"the log has {r.steps} rows; the rerun ({rerun.steps} control steps, "
                     f"every {every}th logged) gives {expected_rows}")
    dt = np.abs(rerun.t[at] - r.t[rows]).max() if len(rows) else np.inf
    if r.steps != expected_rows:
        dt = np.inf
    values = [dt] + [np.abs(getattr(rerun, key)[at] - getattr(r, key)[rows]).max()
                     if len(rows) else np.inf for key in ("q", "x", "tau")]
    checks = [Check(name, "dynamic", float(value), None, TOLERANCES[name], detail)
              for (name, detail), value in zip(RERUN_CHECKS.items(), values, strict=True)]
    return checks, notes
