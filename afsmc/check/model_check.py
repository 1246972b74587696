"""MuJoCo against the analytic model: M(q), bias forces, tip position, Jacobian and the full
forward dynamics.

Used by ``afsmc check-model`` and by the static part of ``afsmc validate``. MuJoCo's task
coordinates (x, y) of the paper are world (x, z): rows 0 and 2 of MuJoCo's site Jacobian.

The analytic side is an ``AnalyticModel`` (``afsmc.check.analytic``) with the plant effects the
scenario declares: rods and armature are in M and h, viscous damping in the acceleration. M, bias,
J and the tip are the terms of eq. (1); they cannot see a force outside M and h (joint damping,
springs, friction loss, gravity compensation, a gear other than 1). The forward-dynamics
comparison can: at each state and torque it sets ``ctrl`` and ``qfrc_applied``, runs
``mj_forward`` and compares MuJoCo's qacc with the analytic qdd = M^-1 (tau + tau_ext - h - D qd),
expressed as the generalized force M (qacc_mj - qdd) that the model does not explain. Friction
loss has no closed form: MuJoCo's own constraint force (``qfrc_constraint``) is added to the
analytic side, and the part of it beyond the declared friction loss counts as unexplained, so a
model with no declared friction, or with more than declared, still fails. For that force to be
the one MuJoCo's qacc obeys, the constraint solver runs to convergence here (``SOLVER_TOLERANCE``):
at its default tolerance (1e-8 on the relative improvement) Newton's method stops after one
iteration where a joint sticks (friction below the friction loss, the arm at rest), with
M qacc - qfrc_smooth - qfrc_constraint up to 7e-4 N m; converged, it is ~1e-15 N m, and the
friction force lies within the friction loss, at rest and in motion.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import ModelIds
from afsmc.arm.params import ArmParams, Payload
from afsmc.check.analytic import AnalyticModel

__all__ = ["TOLERANCE", "ModelDeviation", "compare_model", "sample_states"]

#: Relative deviation above which the model and the analytic equations disagree.
TOLERANCE = 1e-8
PLANE_ROWS = (0, 2)  # world x and z are the paper's task-space x and y
RANDOM_TAU = 100.0  # N m: random joint torques are drawn in [-100, 100] (above Table 2's K)
RANDOM_TAU_EXT = 20.0  # N m: random external generalized forces in [-20, 20]
SOLVER_TOLERANCE = 0.0  # the constraint solver stops only when it cannot improve (friction loss)
SOLVER_ITERATIONS = 100  # at most; two Newton iterations converge the two-joint friction problem


@dataclass(frozen=True)
class ModelDeviation:
    """Largest deviations over the sampled states, each relative to the quantity's size.

    ``mass_matrix``: max |M_mj - M| / max |M|; ``bias``: max |h_mj - h| / max(|h|, 1 N m);
    ``jacobian``: max |J_mj - J| / max |J|; ``tip``: max |x_mj - x| / (L1 + L2);
    ``forward_dynamics``: max |M (qacc_mj - qdd)| / max(|u|, |h|, |M| |qacc_mj|, 1 N m), u = tau +
    tau_ext (+ MuJoCo's friction force, where friction loss is declared; its excess over the
    declared friction loss is added), over every state and torque tried (the unexplained force
    relative to the size of the terms of eq. (1)); ``states``: count; ``torques``: torque pairs
    tried in all.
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
    analytic: AnalyticModel | None = None,
    seed: int = 0,
) -> ModelDeviation:
    """Deviation between ``model`` and the analytic model with ``params`` (and ``payload``).

    The forward dynamics are compared at every state under one seeded random (tau, tau_ext)
    pair, plus ``torques[i]`` (N m, each (2,)) at state i when given (e.g. the logged ones).
    ``analytic``: the analytic model (with its plant effects, e.g. a scenario's); default: the
    paper's arm with ``params``.
    """
    data = mujoco.MjData(model)
    ids = ModelIds.of(model)
    if analytic is None:
        analytic = AnalyticModel.of_params(params, timestep=model.opt.timestep)
    saved = (model.opt.tolerance, model.opt.iterations)
    model.opt.tolerance, model.opt.iterations = SOLVER_TOLERANCE, SOLVER_ITERATIONS
    try:
        return _compare(model, data, ids, params, states, payload, torques, analytic, seed)
    finally:
        model.opt.tolerance, model.opt.iterations = saved


def _compare(model: mujoco.MjModel, data: mujoco.MjData, ids: ModelIds, params: ArmParams,
             states: Iterable[tuple[np.ndarray, np.ndarray]], payload: Payload | None,
             torques: Sequence[tuple[np.ndarray, np.ndarray]] | None,
             analytic: AnalyticModel, seed: int) -> ModelDeviation:
    """``compare_model`` with the solver settings in place."""
    friction = analytic.friction_bound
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
        M = analytic.mass_matrix(q, payload=payload)
        h = analytic.bias(q, qd, payload=payload)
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
            f = data.qfrc_constraint  # zero unless the model has friction loss (or limits)
            explained = np.clip(f, -friction, friction)  # at most the declared friction loss
            qdd = analytic.acceleration(q, qd, u + explained, payload=payload)
            unexplained = np.abs(M @ (data.qacc - qdd)) + np.abs(f - explained)
            size = max(np.abs(u).max(), np.abs(h).max(),
                       np.abs(M).max() * np.abs(data.qacc).max(), 1.0)
            fd = max(fd, float(unexplained.max() / size))
            tried += 1
        worst = np.maximum(worst, [*terms, fd])
        count += 1
    mass_matrix, bias, jacobian, tip, forward = map(float, worst)
    return ModelDeviation(mass_matrix, bias, jacobian, tip, forward, states=count, torques=tried)
