"""MuJoCo against the analytic model: M(q), bias forces, tip position and Jacobian.

Used by ``afsmc check-model`` and by the static part of ``afsmc validate``. MuJoCo's task
coordinates (x, y) of the paper are world (x, z): rows 0 and 2 of MuJoCo's site Jacobian.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import ModelIds
from afsmc.arm.params import ArmParams, Payload

__all__ = ["TOLERANCE", "ModelDeviation", "compare_model", "sample_states"]

#: Relative deviation above which the model and the analytic equations disagree.
TOLERANCE = 1e-8
PLANE_ROWS = (0, 2)  # world x and z are the paper's task-space x and y


@dataclass(frozen=True)
class ModelDeviation:
    """Largest deviations over the sampled states, each relative to the quantity's size.

    ``mass_matrix``: max |M_mj - M| / max |M|; ``bias``: max |h_mj - h| / max(|h|, 1 N m);
    ``jacobian``: max |J_mj - J| / max |J|; ``tip``: max |x_mj - x| / (L1 + L2); ``states``: count.
    """

    mass_matrix: float
    bias: float
    jacobian: float
    tip: float
    states: int

    @property
    def worst(self) -> float:
        return max(self.mass_matrix, self.bias, self.jacobian, self.tip)

    def ok(self, tolerance: float = TOLERANCE) -> bool:
        return self.worst <= tolerance

    def rows(self) -> list[tuple[str, float]]:
        return [
            ("M (mj_fullM)", self.mass_matrix),
            ("bias (qfrc_bias)", self.bias),
            ("J (mj_jacSite)", self.jacobian),
            ("tip (site_xpos)", self.tip),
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
) -> ModelDeviation:
    """Deviation between ``model`` and the analytic model with ``params`` (and ``payload``)."""
    data = mujoco.MjData(model)
    ids = ModelIds.of(model)
    M_mj = np.zeros((model.nv, model.nv))
    jacp = np.zeros((3, model.nv))
    worst = np.zeros(4)
    count = 0
    reach = params.L1 + params.L2
    for q, qd in states:
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M_mj)
        mujoco.mj_jacSite(model, data, jacp, None, ids.tool_site)
        M = dyn.mass_matrix(q, params, payload)
        h = dyn.bias(q, qd, params, payload)
        J = kin.jacobian(q, params, payload)
        x = kin.tip_position(q, params, payload)
        worst = np.maximum(
            worst,
            [
                np.abs(M_mj - M).max() / np.abs(M).max(),
                np.abs(data.qfrc_bias - h).max() / max(np.abs(h).max(), 1.0),
                np.abs(jacp[PLANE_ROWS, :] - J).max() / np.abs(J).max(),
                np.abs(data.site_xpos[ids.tool_site][list(PLANE_ROWS)] - x).max() / reach,
            ],
        )
        count += 1
    mass_matrix, bias, jacobian, tip = map(float, worst)
    return ModelDeviation(mass_matrix, bias, jacobian, tip, states=count)
