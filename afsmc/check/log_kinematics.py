"""The log's rows against themselves through the analytic kinematics (checks of kind "log").

- ``tip_sensor``: the logged tool point x against the analytic x(q) of the payload held;
- ``tau_ext``: the logged external generalized force against J_true(q)^T F_ext, the analytic
  Jacobian of the measured point (the payload held at that row) and the logged F_ext. The
  replay integrates the logged tau_ext, which the plant computed from MuJoCo's site Jacobian;
  this check keeps a wrong tool site, or an F_ext altered after the run, from passing unseen.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.params import Payload
from afsmc.check.analytic import AnalyticModel
from afsmc.check.checks import Check
from afsmc.check.tolerances import TOLERANCES
from afsmc.sim.result import RunResult

__all__ = ["log_kinematics_checks"]


def log_kinematics_checks(r: RunResult, analytic: AnalyticModel,
                          held: Sequence[Payload | None]) -> list[Check]:
    """``tip_sensor`` and ``tau_ext`` over every logged row; ``held[k]``: payload at row k."""
    params = analytic.params
    tip = np.array([np.abs(kin.tip_position(r.q[k], params, held[k]) - r.x[k]).max()
                    for k in range(r.steps)])
    tau_ext = np.array([
        np.abs(analytic.generalized_force(r.q[k], r.F_ext[k], payload=held[k])
               - r.tau_ext[k]).max() for k in range(r.steps)])
    quiet = "" if np.abs(r.F_ext).max() > 0 else "; F_ext is zero in this log"
    return [
        Check("tip_sensor", "log", float(tip.max()), float(np.percentile(tip, 99)),
              TOLERANCES["tip_sensor"], "logged tip sensor vs analytic x(q) (m)"),
        Check("tau_ext", "log", float(tau_ext.max()), float(np.percentile(tau_ext, 99)),
              TOLERANCES["tau_ext"],
              f"logged tau_ext vs analytic J(q)^T F_ext (N m){quiet}"),
    ]
