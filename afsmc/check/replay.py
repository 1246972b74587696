"""Per-step replay (checks ``replay_q``, ``replay_qd``, of kind "dynamic").

From each logged state, one control period of the analytic plant under the logged tau and
tau_ext (held, as the runner holds them) must land on the next logged state. It needs the torque
of every control step: a thinned log (``log.every`` > 1) does not have it (the torques between
logged rows are unknown), so there the replay is not applicable and says why; the rerun covers
such a log.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from afsmc.arm.params import Payload
from afsmc.check.analytic import AnalyticModel
from afsmc.check.checks import Check
from afsmc.check.tolerances import TOLERANCES
from afsmc.sim.result import RunResult

__all__ = ["REPLAY_CHECKS", "replay_checks", "replay_not_applicable"]

REPLAY_CHECKS = {"replay_q": "one analytic control step from each logged state (rad)",
                 "replay_qd": "one analytic control step from each logged state (rad/s)"}


def replay_not_applicable(*, every: int) -> str:
    """Why the replay cannot apply to a log (empty when it can)."""
    if every > 1:
        return f"log.every = {every}: the torques between logged rows are unknown"
    return ""


def replay_checks(r: RunResult, analytic: AnalyticModel, held: Sequence[Payload | None], *,
                  substeps: int, every: int) -> list[Check]:
    """``replay_q`` and ``replay_qd``; ``held[k]``: payload over [t_k, t_k+1]."""
    why = replay_not_applicable(every=every)
    if why:
        return [Check.not_applicable(name, "dynamic", TOLERANCES[name], why, detail)
                for name, detail in REPLAY_CHECKS.items()]
    res_q = np.zeros(r.steps - 1)
    res_qd = np.zeros(r.steps - 1)
    for k in range(r.steps - 1):
        q, qd = analytic.control_step(r.q[k], r.qd[k], r.tau[k], r.tau_ext[k],
                                      payload=held[k], substeps=substeps)
        res_q[k] = np.abs(q - r.q[k + 1]).max()
        res_qd[k] = np.abs(qd - r.qd[k + 1]).max()
    return [
        Check(name, "dynamic", float(res.max()), float(np.percentile(res, 99)),
              TOLERANCES[name], detail)
        for (name, detail), res in zip(REPLAY_CHECKS.items(), (res_q, res_qd), strict=True)
    ]
