"""Can any arm follow a path? Inverse kinematics of the tool point, and the manipulability
margin along a path (the smallest singular value of the tool Jacobian), on the true model.

``inverse_kinematics`` is damped least squares from a start posture (the redundant joints stay
near it); ``check_reach`` follows the path sample by sample from the initial posture and raises
``ReachError`` at the first point the arm cannot reach or where sigma_min(J) falls below the
margin: the preflight of an arm scenario, as the elbow singularity check is the paper arm's.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from afsmc.arm.chain import Chain

__all__ = ["ReachError", "check_reach", "inverse_kinematics"]


class ReachError(ValueError):
    """The tool cannot reach a point, or passes too close to a singular pose."""


def inverse_kinematics(model: mujoco.MjModel, chain: Chain, target: np.ndarray,
                       q_start: np.ndarray, *, tol: float = 1e-10, iterations: int = 200,
                       damping: float = 1e-4) -> tuple[np.ndarray, float]:
    """(q, |x(q) - target|): damped least squares from ``q_start``, steps limited to 0.2 rad."""
    data = mujoco.MjData(model)
    q = np.array(q_start, dtype=float)
    err = math.inf
    for _ in range(iterations):
        data.qpos[chain.qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        r = np.asarray(target, dtype=float) - chain.tool_position(data)
        err = float(np.linalg.norm(r))
        if err < tol:
            break
        J = chain.jacobian(model, data)
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(chain.m), r)
        step = float(np.abs(dq).max())
        q = q + (dq if step <= 0.2 else dq * (0.2 / step))
    return q, err


def check_reach(model: mujoco.MjModel, chain: Chain, points: np.ndarray, times: np.ndarray,
                q0: np.ndarray, *, margin: float, tol: float = 1e-6) -> float:
    """Follow ``points`` (N, m) from ``q0``; returns the smallest sigma_min(J) met. Raises
    ``ReachError`` naming the time where the arm cannot reach the path, sigma_min < margin, or
    the inverse kinematics takes a joint out of the range the file gives it (``limited``)."""
    data = mujoco.MjData(model)
    q = np.asarray(q0, dtype=float)
    worst = math.inf
    limits = [(j, name, *model.jnt_range[model.joint(name).id])
              for j, name in enumerate(chain.joints) if model.jnt_limited[model.joint(name).id]]
    for x, t in zip(points, times, strict=True):
        q, err = inverse_kinematics(model, chain, x, q)
        if err > tol:
            raise ReachError(f"the arm cannot reach the path at t = {t:.3f} s: x_d = "
                             f"{np.round(x, 4).tolist()} m is {err:.3g} m away from the "
                             "closest tool point found")
        for j, name, low, high in limits:  # the file's joint ranges
            if not low <= q[j] <= high:
                raise ReachError(f"joint {name!r} leaves its range [{low:g}, {high:g}] at "
                                 f"t = {t:.3f} s (q = {q[j]:.4g}) to follow the path")
        data.qpos[chain.qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        sigma = float(np.linalg.svd(chain.jacobian(model, data), compute_uv=False)[-1])
        worst = min(worst, sigma)
        if sigma < margin:
            raise ReachError(f"the path comes within sigma_min(J) = {sigma:.3g} m of a "
                             f"singular pose at t = {t:.3f} s (manipulability_margin {margin:g})")
    return worst
