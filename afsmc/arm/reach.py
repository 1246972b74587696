"""Can any arm follow a path? Inverse kinematics of the tool point (and of the tool's
orientation on a pose or pointing task), and the manipulability margin along a path (the
smallest singular value of the tool point's Jacobian), on the true model.

``inverse_kinematics`` is damped least squares from a start posture (the redundant joints stay
near it); ``check_reach`` follows the path sample by sample from the initial posture and raises
``ReachError`` at the first point the arm cannot reach or where sigma_min(J) falls below the
margin: the preflight of an arm scenario, as the elbow singularity check is the paper arm's.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from afsmc.arm import orientation as ori
from afsmc.arm.chain import Chain

__all__ = ["ReachError", "check_reach", "inverse_kinematics"]


class ReachError(ValueError):
    """The tool cannot reach a point, or passes too close to a singular pose."""


def inverse_kinematics(model: mujoco.MjModel, chain: Chain, target: np.ndarray,
                       q_start: np.ndarray, *, tol: float = 1e-10, iterations: int = 200,
                       damping: float = 1e-4, frame: np.ndarray | None = None,
                       axis_frame: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(q, residual): damped least squares from ``q_start``, steps limited to 0.2 rad. The
    residual is |x(q) - target| (m); with a target orientation ``frame`` R_d (3, 3) (a pose
    task) also the orientation error |log(R R_d^T)| (rad), or with ``axis_frame`` Q that of
    the pointed axis |e_p|: the larger of the two."""
    data = mujoco.MjData(model)
    q = np.array(q_start, dtype=float)
    err = math.inf
    for _ in range(iterations):
        data.qpos[chain.qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        r = np.asarray(target, dtype=float) - chain.tool_position(data)
        J = chain.jacobian(model, data)
        if frame is not None:  # the turn too: its error and rows, as the task's own
            R, J_r = chain.tool_rotation(data), chain.rotational_jacobian(model, data)
            if axis_frame is None:
                turn = -ori.orientation_error(R, frame)
            else:
                turn, J_r = -ori.pointing_error(R, frame, axis_frame), \
                    ori.pointing_rows(R, frame, axis_frame) @ J_r
            err = max(float(np.linalg.norm(r)), float(np.linalg.norm(turn)))
            r, J = np.concatenate([r, turn]), np.vstack([J, J_r])
        else:
            err = float(np.linalg.norm(r))
        if err < tol:
            break
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(len(r)), r)
        step = float(np.abs(dq).max())
        q = q + (dq if step <= 0.2 else dq * (0.2 / step))
    return q, err


def check_reach(model: mujoco.MjModel, chain: Chain, points: np.ndarray, times: np.ndarray,
                q0: np.ndarray, *, margin: float, tol: float = 1e-6,
                frames: np.ndarray | None = None, axis_frame: np.ndarray | None = None
                ) -> float:
    """Follow ``points`` (N, m) from ``q0`` (with ``frames`` (N, 3, 3): the pose, or with
    ``axis_frame`` too the pointed axis, ``inverse_kinematics``); returns the smallest
    sigma_min(J) of the tool point met. Raises ``ReachError`` naming the time where the arm
    cannot reach the path, sigma_min < margin, or the inverse kinematics takes a joint out of
    the range the file gives it (``limited``)."""
    data = mujoco.MjData(model)
    q = np.asarray(q0, dtype=float)
    worst = math.inf
    limits = [(j, name, *model.jnt_range[model.joint(name).id])
              for j, name in enumerate(chain.joints) if model.jnt_limited[model.joint(name).id]]
    for i, (x, t) in enumerate(zip(points, times, strict=True)):
        q, err = inverse_kinematics(model, chain, x, q, axis_frame=axis_frame,
                                    frame=None if frames is None else frames[i])
        if err > tol:
            what = "pose" if frames is not None else "tool point"
            raise ReachError(f"the arm cannot reach the path at t = {t:.3f} s: x_d = "
                             f"{np.round(x, 4).tolist()} m is {err:.3g} (m, rad) away from the "
                             f"closest {what} found")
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
