"""The tool's measured and desired orientation along a run of a pose or pointing task, as
quaternions (w, x, y, z), world frame: what the log's /task and the viewer's tool and target
frames show (``afsmc.sim.result.ORIENTATION_SERIES``).

The measured one is the true model's forward kinematics at the recorded joint angles (the
same for either engine); the desired one the path's R_d at the recorded times.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

__all__ = ["orientation_series", "quats_of"]


def quats_of(R: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) (w, x, y, z; w >= 0) of rotation matrices R (N, 3, 3)."""
    out = np.zeros((len(R), 4))
    for k, mat in enumerate(np.asarray(R, dtype=float).reshape(-1, 9)):
        mujoco.mju_mat2Quat(out[k], mat)
    out[out[:, 0] < 0.0] *= -1.0
    return out


def orientation_series(model: mujoco.MjModel, chain: Any, q: np.ndarray,
                       frames: np.ndarray) -> dict[str, np.ndarray]:
    """{"orientation": the tool's quaternions at the joint angles ``q`` (N, n) of ``chain`` on
    ``model``, "orientation_des": those of ``frames`` (N, 3, 3)}."""
    data = mujoco.MjData(model)
    R = np.zeros((len(q), 3, 3))
    for k, qk in enumerate(np.asarray(q, dtype=float)):
        data.qpos[chain.qpos] = qk
        mujoco.mj_kinematics(model, data)
        R[k] = chain.tool_rotation(data)
    return {"orientation": quats_of(R), "orientation_des": quats_of(frames)}
