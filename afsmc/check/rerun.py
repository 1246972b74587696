"""The attached scenario rerun on the analytic plant, compared at the logged times (checks
``trajectory_*``, of kind "dynamic").

The rerun records every control step; a log keeps every ``log.every``-th one (rows 0, every,
2 every, ...), so logged row i is compared with rerun step i * every. The rerun's times at those
steps must equal the logged times (a log with rows missing, extra or shifted fails
``trajectory_t``); then joint angles, tool point and applied torques must agree. Where the
analytic plant cannot include an effect of the logged plant (friction loss) the rerun is not
applicable (``rerun_not_applicable``): it would integrate another arm. A closed loop that
amplifies the last bit makes this rerun part from a right log; ``afsmc.check.resync`` then
restarts it at every logged state, and ``rerun_checks(..., synced=...)`` counts both.
"""

from __future__ import annotations

import numpy as np

from afsmc.check.checks import Check
from afsmc.check.tolerances import TOLERANCES
from afsmc.sim.result import RunResult

__all__ = ["RERUN_CHECKS", "first_failing_row", "rerun_checks", "rerun_not_applicable",
           "rerun_residuals", "rerun_skipped"]

COMPARED = {"trajectory_q": "q", "trajectory_tip": "x", "trajectory_tau": "tau"}

RERUN_CHECKS = {
    "trajectory_t": "logged times vs the analytic rerun's (s)",
    "trajectory_q": "analytic rerun vs log at the logged times: q (rad)",
    "trajectory_tip": "analytic rerun vs log at the logged times: tool point x (m)",
    "trajectory_tau": "analytic rerun vs log at the logged times: tau (N m)",
}


def rerun_skipped(why: str) -> list[Check]:
    return [Check.skipped(name, "dynamic", TOLERANCES[name], why, detail)
            for name, detail in RERUN_CHECKS.items()]


def rerun_not_applicable(why: str) -> list[Check]:
    return [Check.not_applicable(name, "dynamic", TOLERANCES[name], why, detail)
            for name, detail in RERUN_CHECKS.items()]


def rerun_residuals(r: RunResult, rerun: RunResult, *, every: int
                    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The logged rows the rerun reaches, and per row |rerun - log| of q, x and tau (max over
    the two components): ``(rows, {"q": (n,), "x": (n,), "tau": (n,)})``."""
    steps = np.arange(r.steps) * every
    rows = np.flatnonzero(steps < rerun.steps)
    at = steps[rows]
    return rows, {key: np.abs(getattr(rerun, key)[at] - getattr(r, key)[rows]).max(axis=1)
                  if len(rows) else np.zeros(0) for key in COMPARED.values()}


def first_failing_row(r: RunResult, rerun: RunResult, *, every: int) -> int | None:
    """The first logged row at which q, x or tau leaves its tolerance (None: none does)."""
    rows, res = rerun_residuals(r, rerun, every=every)
    bad = np.zeros(len(rows), dtype=bool)
    for name, key in COMPARED.items():
        bad |= res[key] > TOLERANCES[name]
    hits = np.flatnonzero(bad)
    return int(rows[hits[0]]) if len(hits) else None


def rerun_checks(r: RunResult, rerun: RunResult, *, every: int, before_step: int | None = None,
                 synced: dict[str, np.ndarray] | None = None) -> tuple[list[Check], list[str]]:
    """The four checks of a log ``r`` (thinned by ``every``) against its full-rate ``rerun``;
    ``before_step``: compare only the rows logged before that control step; ``synced``: the
    synced rerun's residuals at every row (``afsmc.check.resync``), which then count too."""
    notes: list[str] = []
    expected_rows = -(-rerun.steps // every)  # ceil: rows 0, every, ... below rerun.steps
    rows, res = rerun_residuals(r, rerun, every=every)
    at = rows * every
    if r.steps != expected_rows:
        notes.append(f"the log has {r.steps} rows; the rerun ({rerun.steps} control steps, "
                     f"every {every}th logged) gives {expected_rows}")
    dt = np.abs(rerun.t[at] - r.t[rows]).max() if len(rows) else np.inf
    if r.steps != expected_rows:
        dt = np.inf
    kept = slice(None) if before_step is None else at < before_step
    values = [dt] + [res[key][kept].max() if len(res[key][kept]) else np.inf
                     for key in COMPARED.values()]
    until = "" if before_step is None else f" (rows before t = {rerun.t[before_step]:.6g} s)"
    if synced is not None and before_step is not None:
        values = [dt] + [max(res[key][kept].max(initial=0.0), synced[key].max(initial=0.0))
                         for key in COMPARED.values()]
        until = (f" (from t = 0 before t = {rerun.t[before_step]:.6g} s; restarted at every "
                 "logged state)")
    checks = [Check(name, "dynamic", float(value), None, TOLERANCES[name],
                    detail + ("" if name == "trajectory_t" else until))
              for (name, detail), value in zip(RERUN_CHECKS.items(), values, strict=True)]
    return checks, notes
