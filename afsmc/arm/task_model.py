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
from afsmc.arm.chain import Chain
from afsmc.arm.params import ArmParams, Payload

__all__ = ["ModelSource", "NominalArm", "TaskModel", "TwoLinkNominal"]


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
                 spec: mujoco.MjSpec | None = None) -> None:
        """``spec``: the MJCF the model was compiled from (a batch attaches copies of it)."""
        if not 0 < rcond < 1:
            raise ValueError("regularisation.rcond: must be in (0, 1)")
        self.model = model
        self.spec = spec
        self.chain = chain
        self.data = mujoco.MjData(model)
        self.rcond = float(rcond)
        self.m, self.n = chain.m, chain.n
        self._M = np.zeros((model.nv, model.nv))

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
        return TaskModel(J, M_x, H_x, M, h, Jbar, N_T, sigma, regularised)
