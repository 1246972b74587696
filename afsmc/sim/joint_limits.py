"""When a joint's limit constraint acted during a run: MuJoCo's own activation rule at the
recorded joint angles, the same for either engine.

MuJoCo adds a joint's limit constraint to a step when the joint is ``limited`` and its
distance to an end of its ``range`` is below the joint's ``margin`` (default 0: past the end).
The run records q at every control step, so the steps at which a limit acted are read off
it: one warning event at the first such step of each joint, and ``info["joint_limit_steps"]``
(how many control steps each joint spent on its limit).
"""

from __future__ import annotations

import mujoco
import numpy as np

from afsmc.sim.result import EventRecord

__all__ = ["limit_acting", "limit_events"]


def limit_acting(model: mujoco.MjModel, joints: tuple[str, ...], q: np.ndarray) -> np.ndarray:
    """(N,) bool: at which of the joint angles ``q`` (N, n) some limit constraint acts."""
    out = np.zeros(len(q), dtype=bool)
    for j, name in enumerate(joints):
        jid = model.joint(name).id
        if model.jnt_limited[jid]:
            low, high = model.jnt_range[jid]
            margin = float(model.jnt_margin[jid])
            out |= (q[:, j] - low < margin) | (high - q[:, j] < margin)
    return out


def limit_events(model: mujoco.MjModel, joints: tuple[str, ...], t: np.ndarray,
                 q: np.ndarray) -> tuple[list[EventRecord], dict[str, int]]:
    """(one warning per joint whose limit acted, at its first step; steps on the limit per
    joint) for the joint angles ``q`` (N, n) of the chain's ``joints`` at times ``t``."""
    events: list[EventRecord] = []
    steps: dict[str, int] = {}
    for j, name in enumerate(joints):
        jid = model.joint(name).id
        if not model.jnt_limited[jid]:
            continue
        low, high = model.jnt_range[jid]
        margin = float(model.jnt_margin[jid])
        acting = (q[:, j] - low < margin) | (high - q[:, j] < margin)
        if not acting.any():
            continue
        k = int(np.argmax(acting))
        side = "lower" if q[k, j] - low < margin else "upper"
        steps[name] = int(acting.sum())
        events.append(EventRecord(
            float(t[k]), k, "warning",
            f"joint limit: {name!r} at its {side} end ({low if side == 'lower' else high:g} rad)"
            f" from t = {t[k]:.4f} s, on it for {steps[name]} control steps", "warning",
            {"joint": name, "steps": steps[name]}))
    return events, steps
