"""The compute cost of a control law: microseconds per call on recorded inputs.

The paper's central claim for AFSMC (80) is a low computational load (few SISO rules, few
adaptation laws). This measures it: each law is fed the same recorded sequence of
measurements and references and timed with ``time.perf_counter`` (median of repeats).
"""

from __future__ import annotations

import time

import numpy as np

from afsmc.control.base import TaskSpaceController
from afsmc.sim.result import RunResult

__all__ = ["controller_call_us"]


def controller_call_us(controller: TaskSpaceController, result: RunResult, *,
                       calls: int = 2000, repeats: int = 5) -> float:
    """Median over ``repeats`` of the mean time (µs) of one ``controller.step`` call, replaying
    the first ``calls`` recorded steps of ``result``."""
    n = min(calls, result.steps)
    rows = [dict(q=result.q[k], qd=result.qd[k], x=result.x[k], xd=result.xd[k],
                 x_des=result.x_des[k], xd_des=result.xd_des[k],
                 xdd_des=np.zeros(2)) for k in range(n)]
    times = []
    for _ in range(repeats):
        controller.reset()
        t0 = time.perf_counter()
        for kw in rows:
            controller.step(**kw)
        times.append((time.perf_counter() - t0) / n * 1e6)
    controller.reset()
    return float(np.median(times))
