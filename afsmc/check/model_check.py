"""MuJoCo against the analytic model: M(q), bias forces, tip position, Jacobian and the full
forward dynamics.

Used by ``afsmc check-model`` and by the static part of ``afsmc validate``. MuJoCo's task
coordinates (x, y) of the paper are world (x, z): rows 0 and 2 of MuJoCo's site Jacobian.

M, bias, J and the tip are the terms of eq. (1); they cannot see a force that eq. (1) lacks
(joint damping, springs, friction loss, gravity compensation, a gear other than 1). The
forward-dynamics comparison can: at each state and torque it sets ``ctrl`` and
``qfrc_applied``, runs ``mj_forward`` and compares MuJoCo's qacc with the analytic
qdd = M^-1 (tau + tau_ext - h) of ``afsmc.check.analytic``, expressed as the generalized force
M (qacc_mj - qdd) that eq. (1) does not explain.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import ModelIds
from afsmc.arm.params import ArmParams, Payload
from afsmc.check.analytic import AnalyticModel

__all__ = ["TOLERANCE", "ModelDeviation", "compare_model", "sample_states"]

#: qdd (rad/s^2) from (q, qd, u = tau + tau_ext), each (2,): the analytic side of eq. (1).
Acceleration = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

#: Relative deviation above which the model and the analytic equations disagree.
TOLERANCE = 1e-8
PLANE_ROWS = (0, 2)  # world x and z are the paper's task-space x and y
RANDOM_TAU = 100.0  # N m: random joint torques are drawn in [-100, 100] (above Table 2's K)
RANDOM_TAU_EXT = 20.0  # N m: random external generalized forces in [-20, 20]


@dataclass(frozen=True)
class ModelDeviation:
    """Largest deviations over the sampled states, each relative to the quantity's size.

    ``mass_matrix``: max |M_mj - M| / max |M|; ``bias``: max |h_mj - h| / max(|h|, 1 N m);
    ``jacobian``: max |J_mj - J| / max |J|; ``tip``: max |x_mj - x| / (L1 + L2);
    ``forward_dynamics``: max |M (qacc_mj - qdd)| / max(|u|, |h|, |M| |qacc_mj|, 1 N m), u = tau +
    tau_ext, over every state and torque tried (the unexplained force relative to the size of
    the terms of eq. (1)); ``states``: count; ``torques``: torque pairs tried in all.
    """

    mass_matrix: float
    bias: float
    jacobian: float
    tip: float
    forward_dynamics: float
    states: int
    torques: int = 0

    @property
    def terms(self) -> float:
        """The worst of the eq. (1) terms alone (M, bias, J, tip)."""
        return max(self.mass_matrix, self.bias, self.jacobian, self.tip)

    @property
    def worst(self) -> float:
        return max(self.terms, self.forward_dynamics)

    def ok(self, tolerance: float = TOLERANCE) -> bool:
        return self.worst <= tolerance

    def rows(self) -> list[tuple[str, float]]:
        return [
            ("M (mj_fullM)", self.mass_matrix),
            ("bias (qfrc_bias)", self.bias),
            ("J (mj_jacSite)", self.jacobian),
            ("tip (site_xpos)", self.tip),
            ("qacc (mj_forward)", self.forward_dynamics),
        ]


def sample_states(
    n: int, *, seed: int = 0, min_sin_q2: float = 0.05
) -> list[tuple[np.ndarray, np.ndarray]]:
    """n seeded joint states (q in [-pi, pi], qd in [-3, 3] rad/s), |sin q2| >= min_sin_q2."""
    rng = np.random.default_rng(seed)
    out: list[tuple[np.ndarray, np.ndarray]] = []
    while len(out) < n:
        q = rng.uniform(-np.pi, np.pi, 2)
        if abs(np.sin(q[1])) >= min_sin_q2:
            out.append((q, rng.uniform(-3.0, 3.0, 2)))
    return out


def compare_model(
    model: mujoco.MjModel,
    params: ArmParams,
    states: Iterable[tuple[np.ndarray, np.ndarray]],
    *,
    payload: Payload | None = None,
    torques: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
    acceleration: Acceleration | None = None,
    seed: int = 0,
) -> ModelDeviation:
    """Deviation between ``model`` and the analytic model with ``params`` (and ``payload``).

    The forward dynamics are compared at every state under one seeded random (tau, tau_ext)
    pair, plus ``torques[i]`` (N m, each (2,)) at state i when given (e.g. the logged ones).
    ``acceleration``: the analytic qdd(q, qd, tau + tau_ext); default: the analytic plant of
    ``params`` and ``payload`` (``AnalyticModel``).
    """
    data = mujoco.MjData(model)
    ids = ModelIds.of(model)
    if acceleration is None:
        analytic = AnalyticModel.of_params(params, timestep=model.opt.timestep)

        def acceleration(q, qd, u):
            return analytic.acceleration(q, qd, u, payload=payload)

    actuators = [ids.act_tau1, ids.act_tau2]
    rng = np.random.default_rng(seed)
    M_mj = np.zeros((model.nv, model.nv))
    jacp = np.zeros((3, model.nv))
    worst = np.zeros(5)
    count = tried = 0
    reach = params.L1 + params.L2
    for i, (q, qd) in enumerate(states):
        data.qpos[:], data.qvel[:] = q, qd
        data.ctrl[:], data.qfrc_applied[:] = 0.0, 0.0
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M_mj)
        mujoco.mj_jacSite(model, data, jacp, None, ids.tool_site)
        M = dyn.mass_matrix(q, params, payload)
        h = dyn.bias(q, qd, params, payload)
        J = kin.jacobian(q, params, payload)
        x = kin.tip_position(q, params, payload)
        terms = [
            np.abs(M_mj - M).max() / np.abs(M).max(),
            np.abs(data.qfrc_bias - h).max() / max(np.abs(h).max(), 1.0),
            np.abs(jacp[PLANE_ROWS, :] - J).max() / np.abs(J).max(),
            np.abs(data.site_xpos[ids.tool_site][list(PLANE_ROWS)] - x).max() / reach,
        ]
        pairs = [(rng.uniform(-RANDOM_TAU, RANDOM_TAU, 2),
                  rng.uniform(-RANDOM_TAU_EXT, RANDOM_TAU_EXT, 2))]
        if torques is not None:
            pairs.append(torques[i])
        fd = 0.0
        for tau, tau_ext in pairs:
            data.ctrl[actuators] = tau
            data.qfrc_applied[:] = tau_ext
            mujoco.mj_forward(model, data)
            u = np.asarray(tau, dtype=float) + np.asarray(tau_ext, dtype=float)
            unexplained = M @ (data.qacc - acceleration(q, qd, u))
            size = max(np.abs(u).max(), np.abs(h).max(),
                       np.abs(M).max() * np.abs(data.qacc).max(), 1.0)
            fd = max(fd, float(np.abs(unexplained).max() / size))
            tried += 1
        worst = np.maximum(worst, [*terms, fd])
        count += 1
    mass_matrix, bias, jacobian, tip, forward = map(float, worst)
    return ModelDeviation(mass_matrix, bias, jacobian, tip, forward, states=count, torques=tried)
