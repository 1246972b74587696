"""The controller's task-space model of any arm, from MuJoCo on its nominal model (as mjctrl).

``NominalArm(model, chain).at(q, qd)`` sets the measured joint state on the *nominal* model's
own data and reads J_hat (tool point, m x n), M_hat (n x n, ``mj_fullM``), h_hat (n,
``qfrc_bias``: Coriolis, centrifugal, gravity) and dJ/dt, then forms the task-space model

    M_x = (J M^-1 J^T)^-1,   H_x = M_x (J M^-1 h - Jdot qd),   Jbar = M^-1 J^T M_x,

and the dynamically consistent null-space projector N^T = I - J^T Jbar^T. Near a singular pose
J M^-1 J^T is ill-conditioned: its inverse is a pseudo-inverse that drops the singular values
below ``rcond`` times the largest (mjctrl's ``pinv(..., rcond=1e-2)``), and ``regularised``
says when that acted. The true model is never seen here.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm.chain import Chain

__all__ = ["NominalArm", "TaskModel"]


@dataclass(frozen=True, slots=True)
class TaskModel:
    """The nominal model at one state: J (m/rad) (m, n), M (n, n), h (n,), M_x (kg) (m, m),
    H_x (N) (m,), Jbar (n, m), N_T = I - J^T Jbar^T (n, n), sigma_min of J (m), regularised."""

    J: np.ndarray
    M: np.ndarray
    h: np.ndarray
    M_x: np.ndarray
    H_x: np.ndarray
    Jbar: np.ndarray
    N_T: np.ndarray
    sigma_min: float
    regularised: bool


class NominalArm:
    """MuJoCo on the controller's (nominal) model of an arm."""

    def __init__(self, model: mujoco.MjModel, chain: Chain, *, rcond: float = 1e-2) -> None:
        if not 0 < rcond < 1:
            raise ValueError("regularisation.rcond: must be in (0, 1)")
        self.model = model
        self.chain = chain
        self.data = mujoco.MjData(model)
        self.rcond = float(rcond)
        self._M = np.zeros((model.nv, model.nv))

    def at(self, q: np.ndarray, qd: np.ndarray) -> TaskModel:
        m, d, ch = self.model, self.data, self.chain
        d.qpos[ch.qpos], d.qvel[ch.dof] = q, qd
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, self._M)
        dof = ch.dof
        M = self._M[np.ix_(dof, dof)].copy()
        h = d.qfrc_bias[dof].copy()
        J = ch.jacobian(m, d)
        Jdot = ch.jacobian_dot(m, d)
        Minv_JT = np.linalg.solve(M, J.T)
        Mx_inv = J @ Minv_JT
        sv = np.linalg.svd(Mx_inv, compute_uv=False)
        regularised = bool(sv[-1] < self.rcond * sv[0])
        M_x = np.linalg.pinv(Mx_inv, rcond=self.rcond) if regularised else np.linalg.inv(Mx_inv)
        H_x = M_x @ (J @ np.linalg.solve(M, h) - Jdot @ np.asarray(qd, dtype=float))
        Jbar = Minv_JT @ M_x
        N_T = np.eye(len(dof)) - J.T @ Jbar.T
        sigma = float(np.linalg.svd(J, compute_uv=False)[-1])
        return TaskModel(J, M, h, M_x, H_x, Jbar, N_T, sigma, regularised)
