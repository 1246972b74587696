"""The controller's task-space model of an arm at the measured state: one interface, two sources.

A law sees its arm only through a *nominal model source*: ``source.at(q, qd)`` gives a
``TaskModel`` (J_hat, M_x_hat, H_x_hat and the null-space terms) of the nominal (mis-estimated)
arm, ``source.set_payload(payload)`` tells it of a grasp or release, ``source.m`` and
``source.n`` are the task and joint dimensions. The true model is never seen here.

- ``NominalArm(model, chain)``: MuJoCo on the nominal MJCF of any arm (as mjctrl). It sets the
  measured state on the nominal model's own data and reads J_hat (m x n), M_hat (``mj_fullM``),
  h_hat (``qfrc_bias``: Coriolis, centrifugal, gravity) and dJ/dt, then forms

      M_x = (J M^-1 J^T)^-1,   H_x = M_x (J M^-1 h - Jdot qd),   Jbar = M^-1 J^T M_x,

  and the dynamically consistent null-space projector N^T = I - J^T Jbar^T. Near a singular
  pose J M^-1 J^T is ill-conditioned: its inverse is a pseudo-inverse that drops the singular
  values below ``rcond`` times the largest (mjctrl's ``pinv(..., rcond=1e-2)``), and
  ``regularised`` says when that acted.
- ``TwoLinkNominal(params, payload)``: the paper's two-link arm from its closed forms (1)-(6)
  and (11)-(12) (``afsmc.arm.dynamics.task_space_model``), n = m = 2, so there is no null
  space; near the elbow singularity it raises ``SingularConfiguration``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import mujoco
import numpy as np

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm import orientation as ori
from afsmc.arm.chain import Chain
from afsmc.arm.params import ArmParams, Payload

__all__ = ["TASKS", "ModelSource", "NominalArm", "TaskModel", "TwoLinkNominal"]

TASKS = ("position", "pose", "pointing")


@dataclass(frozen=True, slots=True)
class TaskModel:
    """The nominal model at one state: J (m/rad) (m, n), M_x (kg) (m, m), H_x (N) (m,); for
    an arm with a null space (n > m) also M (n, n), h (n,), Jbar (n, m) and
    N_T = I - J^T Jbar^T (n, n); sigma_min of J (m) and whether M_x was regularised."""

    J: np.ndarray
    M_x: np.ndarray
    H_x: np.ndarray
    M: np.ndarray | None = None
    h: np.ndarray | None = None
    Jbar: np.ndarray | None = None
    N_T: np.ndarray | None = None
    sigma_min: float = float("nan")
    regularised: bool = False


class ModelSource(Protocol):
    """What a law reads of its arm: the nominal task model at a measured state."""

    m: int
    n: int

    def at(self, q: np.ndarray, qd: np.ndarray) -> TaskModel: ...
    def set_payload(self, payload: Any) -> None: ...


class TwoLinkNominal:
    """The paper's arm as its controller believes it: ``params`` (the nominal Table 1) and the
    payload it knows of (None until a scenario tells it of a grasp)."""

    m = 2
    n = 2
    rcond = 0.0  # no pseudo-inverse: a singular pose raises SingularConfiguration

    def __init__(self, params: ArmParams, payload: Payload | None = None) -> None:
        self.params = params
        self.payload = payload

    def at(self, q: np.ndarray, qd: np.ndarray) -> TaskModel:
        J, M_x, H_x = dyn.task_space_model(q, qd, self.params, self.payload)
        return TaskModel(J, M_x, H_x)

    def tip(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The measured point and its velocity by the nominal kinematics (feedback nominal_fk)."""
        return (kin.tip_position(q, self.params, self.payload),
                kin.jacobian(q, self.params, self.payload) @ qd)

    def set_payload(self, payload: Payload | None) -> None:
        self.payload = payload


class NominalArm:
    """MuJoCo on the controller's (nominal) model of an arm."""

    def __init__(self, model: mujoco.MjModel, chain: Chain, *, rcond: float = 1e-2,
                 spec: mujoco.MjSpec | None = None, task: str = "position",
                 axis: tuple[float, float, float] | None = None) -> None:
        """``spec``: the MJCF the model was compiled from (a batch attaches copies of it).
        ``task``: "position" (the tool point on the chain's task axes, m of them), "pose"
        (the tool point in 3-D and the tool's orientation: m = 6, the rows of J the tool
        point's linear then its angular velocity, omega = J_r qd) or "pointing" (the tool
        point and the direction of its tool-frame ``axis``: m = 5, the last two rows T J_r
        across the axis in the target's pointing frame, ``afsmc.arm.orientation``)."""
        if not 0 < rcond < 1:
            raise ValueError("regularisation.rcond: must be in (0, 1)")
        if task not in TASKS:
            raise ValueError(f"task: must be one of {', '.join(TASKS)}")
        self.m = {"position": chain.m, "pose": 6, "pointing": 5}[task]
        if task != "position" and (chain.axes != (0, 1, 2) or chain.n < self.m):
            raise ValueError(f"task: a {task} task needs a spatial arm of {self.m} joints or "
                             f"more (this one has {chain.n}, task axes {chain.axes})")
        if (task == "pointing") != (axis is not None):
            raise ValueError("task: give the pointed axis with the pointing task, and only then")
        self.axis_frame = None if axis is None else ori.axis_frame(axis)
        self.target = np.eye(3)  # a pointed axis's R_d: its coordinates' frame (set_target)
        self.model = model
        self.spec = spec
        self.chain = chain
        self.task = task
        self.data = mujoco.MjData(model)
        self.rcond = float(rcond)
        self.n = chain.n
        self._M = np.zeros((model.nv, model.nv))

    def set_target(self, R_d: np.ndarray) -> None:
        """The target orientation R_d (3, 3) whose pointing frame a pointed axis's rows are
        taken in (the loop sets it every step; the pose and position tasks ignore it)."""
        self.target = np.asarray(R_d, dtype=float).reshape(3, 3)

    def set_payload(self, payload: Any) -> None:
        """Grasp (a ``Payload3``) or release (None) on the nominal model."""
        from afsmc.arm.estimate import place_payload

        place_payload(self.model, self.data, self.chain.tool, payload)

    def tip(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tool point and its velocity J_hat qd by the nominal kinematics (nominal_fk)."""
        m, d, ch = self.model, self.data, self.chain
        d.qpos[ch.qpos], d.qvel[ch.dof] = q, qd
        mujoco.mj_forward(m, d)
        return ch.tool_position(d), ch.jacobian(m, d) @ np.asarray(qd, dtype=float)

    def tool_frame(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tool's orientation R and world angular velocity J_r_hat qd by the nominal
        kinematics (a pose task's nominal_fk)."""
        m, d, ch = self.model, self.data, self.chain
        d.qpos[ch.qpos], d.qvel[ch.dof] = q, qd
        mujoco.mj_forward(m, d)
        return ch.tool_rotation(d), ch.rotational_jacobian(m, d) @ np.asarray(qd, dtype=float)

    def at(self, q: np.ndarray, qd: np.ndarray) -> TaskModel:
        m, d, ch = self.model, self.data, self.chain
        d.qpos[ch.qpos], d.qvel[ch.dof] = q, qd
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, self._M)
        dof = ch.dof
        M = self._M[np.ix_(dof, dof)].copy()
        h = d.qfrc_bias[dof].copy()
        J, Jdot = ch.jacobian(m, d), ch.jacobian_dot(m, d)
        if self.task != "position":  # the turn's rows: all three, or across the axis
            Jr, Jrdot = ch.rotational_jacobian(m, d), ch.rotational_jacobian_dot(m, d)
            if self.axis_frame is not None:  # T J_r: across the axis, in R_d's frame
                T = ori.pointing_rows(ch.tool_rotation(d), self.target, self.axis_frame)
                Jr, Jrdot = T @ Jr, T @ Jrdot
            J, Jdot = np.vstack([J, Jr]), np.vstack([Jdot, Jrdot])
        Minv_JT = np.linalg.solve(M, J.T)
        Mx_inv = J @ Minv_JT
        if self.task != "position":  # metres and radians: judge the conditioning without units
            diag = np.diag(Mx_inv)  # (a zero row of J: that axis left unscaled)
            d = np.where(diag > 0.0, np.sqrt(np.abs(diag)), 1.0)
            M_x, regularised = self._inverse(Mx_inv / np.outer(d, d))
            M_x = M_x / np.outer(d, d)
        else:
            M_x, regularised = self._inverse(Mx_inv)
        H_x = M_x @ (J @ np.linalg.solve(M, h) - Jdot @ np.asarray(qd, dtype=float))
        Jbar = Minv_JT @ M_x
        N_T = np.eye(len(dof)) - J.T @ Jbar.T
        sigma = float(np.linalg.svd(J[:3] if self.task != "position" else J,
                                    compute_uv=False)[-1])
        return TaskModel(J, M_x, H_x, M, h, Jbar, N_T, sigma, regularised)

    def _inverse(self, A: np.ndarray) -> tuple[np.ndarray, bool]:
        """A^-1, or its pseudo-inverse dropping the singular values below rcond x the largest
        (and whether it did)."""
        sv = np.linalg.svd(A, compute_uv=False)
        regularised = bool(sv[-1] < self.rcond * sv[0])
        return (np.linalg.pinv(A, rcond=self.rcond) if regularised else np.linalg.inv(A),
                regularised)
