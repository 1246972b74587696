"""Numbers the report derives from a run beyond the standard metrics row (afsmc.metrics).

Each function takes a ``RunResult`` and plain model values and returns plain numbers; the
sentences built on them live in ``afsmc.paper.verdicts``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afsmc import metrics
from afsmc.arm import dynamics
from afsmc.arm.params import ArmParams, Payload
from afsmc.sim.result import RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = [
    "EventResponse",
    "event_responses",
    "largest_difference",
    "model_force",
    "robust_share",
    "smaller_share",
    "switching_swing",
    "torque_band",
]


def _late(result: RunResult) -> np.ndarray:
    return metrics.after(result.t)


def _rows(result: RunResult, mask: np.ndarray, most: int) -> np.ndarray:
    idx = np.flatnonzero(mask)
    return idx[:: max(1, len(idx) // most)] if len(idx) else idx


def switching_swing(result: RunResult, nominal: ArmParams, K, *,
                    payload: Payload | None = None, samples: int = 500) -> np.ndarray:
    """Largest peak-to-peak torque swing of a switching term J_hat^T K sgn(s) along the run.

    Per joint j: max over the visited q of 2 sum_i |J_hat_ij(q)| K_i (N m), shape (2,); K (N)
    shape (2,). This bounds how far sgn(s) alone can move the torque.
    """
    from afsmc.arm import kinematics as kin

    K = np.asarray(K, dtype=float)
    swing = np.zeros(2)
    for k in _rows(result, np.ones(result.steps, bool), samples):
        J = kin.jacobian(result.q[k], nominal, payload)
        swing = np.maximum(swing, 2.0 * np.abs(J).T @ K)
    return swing


def torque_band(result: RunResult) -> np.ndarray:
    """(min, max) of each joint's torque after convergence (N m), shape (2, 2): [joint, lo/hi]."""
    tau = result.tau[_late(result)]
    if not len(tau):
        return np.full((2, 2), np.nan)
    return np.stack([tau.min(axis=0), tau.max(axis=0)], axis=1)


def model_force(result: RunResult, rows: np.ndarray, trajectory: Trajectory, nominal: ArmParams,
                lam, *, payload: Payload | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The model compensation of every law at the given rows, eq. (20): F_hat = M_x_hat xdd_r +
    H_x_hat with xdd_r = xdd_d - lambda edot, and its torque J_hat^T F_hat.

    Recomputed from the logged state (tip x, xd; joints q, qd) with the nominal model; shapes
    (len(rows), 2) in N and N m.
    """
    lam = np.asarray(lam, dtype=float)
    F_hat = np.zeros((len(rows), 2))
    tau_hat = np.zeros((len(rows), 2))
    _, _, xdd_d = trajectory.sample(result.t[rows])
    for i, k in enumerate(rows):
        J, M_x, H_x = dynamics.task_space_model(result.q[k], result.qd[k], nominal, payload)
        edot = result.xd[k] - result.xd_des[k]
        F_hat[i] = M_x @ (xdd_d[i] - lam * edot) + H_x
        tau_hat[i] = J.T @ F_hat[i]
    return F_hat, tau_hat


def robust_share(result: RunResult, trajectory: Trajectory, nominal: ArmParams, lam, *,
                 payload: Payload | None = None, samples: int = 2000) -> np.ndarray:
    """Share of the torque after convergence that is not model compensation, per joint:
    rms(tau - J_hat^T F_hat) / rms(tau), shape (2,); 0 = the law's torque is all F_hat."""
    rows = _rows(result, _late(result), samples)
    if not len(rows):
        return np.full(2, np.nan)
    _, tau_hat = model_force(result, rows, trajectory, nominal, lam, payload=payload)
    tau = result.tau[rows]
    return metrics.rms(tau - tau_hat) / metrics.rms(tau)


def smaller_share(a: RunResult, b: RunResult) -> np.ndarray:
    """Share of the samples after convergence at which |tau| of ``a`` is below that of ``b``,
    per joint, shape (2,) in [0, 1] (both runs on the same time grid)."""
    n = min(a.steps, b.steps)
    late = _late(a)[:n]
    if not late.any():
        return np.full(2, np.nan)
    return (np.abs(a.tau[:n][late]) < np.abs(b.tau[:n][late])).mean(axis=0)


def largest_difference(a: RunResult, b: RunResult) -> np.ndarray:
    """max |tau_a - tau_b| after convergence, per joint (N m), shape (2,) (same time grid)."""
    n = min(a.steps, b.steps)
    late = _late(a)[:n]
    if not late.any():
        return np.full(2, np.nan)
    return np.abs(a.tau[:n][late] - b.tau[:n][late]).max(axis=0)


@dataclass(frozen=True)
class EventResponse:
    """What one payload event did to the tracking error |e| (m), all read from the run.

    ``jump``: |e(t_k) - e(t_k-1)| at the event's step; ``peak``: max |e| from the event to the
    next one (or the end); ``recovery``: seconds from the event until |e|, past its peak, is
    below 10 % of it (NaN if it never is); ``final``: max |e| over the window's last ``tail``
    seconds.
    """

    t: float
    kind: str
    jump: float
    peak: float
    recovery: float
    final: float
    window_end: float
    tail: float


def event_responses(result: RunResult, *, tail: float = 0.5) -> list[EventResponse]:
    """One ``EventResponse`` per grasp or release in the run, in time order."""
    events = sorted((ev for ev in result.events if ev.kind in ("grasp", "release")),
                    key=lambda ev: ev.t)
    norm = np.linalg.norm(result.e, axis=1)
    out = []
    for i, ev in enumerate(events):
        k = ev.step
        end = events[i + 1].step if i + 1 < len(events) else result.steps
        window = norm[k:end]
        if not len(window) or k < 1:
            continue
        jump = float(np.linalg.norm(result.e[k] - result.e[k - 1]))
        peak = float(window.max())
        top = int(window.argmax())
        below = np.flatnonzero(window[top:] < 0.1 * peak)
        recovery = float((top + below[0]) * result.dt) if len(below) else float("nan")
        n_tail = max(1, round(tail / result.dt))
        out.append(EventResponse(ev.t, ev.kind, jump, peak, recovery,
                                 float(window[-n_tail:].max()),
                                 float(result.t[end - 1]), tail))
    return out
