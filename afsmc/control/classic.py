"""Classic baselines: task-space computed torque and super-twisting sliding mode."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController, as_gain_matrix, as_pair
from afsmc.control.spec import LawSpec, Matrix2, PosPair, param

__all__ = ["ComputedTorque", "SuperTwisting"]


class ComputedTorqueSpec(LawSpec):
    Kp: PosPair = param([4900.0, 4900.0], "1/s^2", "position gain (w^2, w = 70 rad/s)",
                        tune=(100.0, 1e5), log=True)
    Kd: PosPair = param([140.0, 140.0], "1/s", "velocity gain (2 w)", tune=(10.0, 1000.0),
                        log=True)


class SuperTwistingSpec(LawSpec):
    beta: Matrix2 = param([[80.0, 0.0], [0.0, 80.0]], "N s/m", "damping gain",
                          tune=(1.0, 1000.0), log=True)
    k1: PosPair = param([40.0, 40.0], "N (m/s)^-1/2", "twisting gain", tune=(1.0, 500.0),
                        log=True)
    k2: PosPair = param([200.0, 200.0], "N/s", "integral gain", tune=(1.0, 5000.0), log=True)


class ComputedTorque(TaskSpaceController):
    """Task-space computed torque on the nominal model with PD feedback:

        F = M_x_hat (xdd_d - Kd edot - Kp e) + H_x_hat.

    Kp (1/s^2), Kd (1/s), shape (2,). No robust term: it shows what the model error costs.
    """

    name = "computed_torque"
    Spec = ComputedTorqueSpec
    term_names: ClassVar[tuple[str, ...]] = ("pd",)

    def __init__(self, *, Kp, Kd, **common) -> None:
        self.Kp = as_pair(Kp, "Kp")
        self.Kd = as_pair(Kd, "Kd")
        super().__init__(**common)

    def force(self, sl: Sliding, model: NominalModel):
        pd = -self.Kd * sl.edot - self.Kp * sl.e
        return model.M_x @ (sl.xdd_d + pd) + model.H_x, {"pd": pd}


class SuperTwisting(TaskSpaceController):
    """Second-order sliding mode (super-twisting algorithm) on the paper's surface s:

        F = F_hat - beta s - k1 |s|^(1/2) sgn(s) + v,   dv/dt = -k2 sgn(s).

    k1 (N (m/s)^-1/2), k2 (N/s), shape (2,); beta (N s/m) (2, 2). Adaptive state: v (N), (2,).
    The discontinuity acts on dv/dt only, so F is continuous.
    """

    name = "super_twisting"
    Spec = SuperTwistingSpec
    term_names: ClassVar[tuple[str, ...]] = ("twisting", "v", "damping")

    def __init__(self, *, k1, k2, beta, **common) -> None:
        self.k1 = as_pair(k1, "k1")
        self.k2 = as_pair(k2, "k2")
        self.beta = as_gain_matrix(beta, "beta")
        super().__init__(**common)

    def initial_state(self) -> np.ndarray:
        return np.zeros(2)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ("v_x", "v_y")

    def force(self, sl: Sliding, model: NominalModel):
        twisting = self.k1 * np.sqrt(np.abs(sl.s)) * np.sign(sl.s)
        damping = self.beta @ sl.s
        v = self.state.copy()
        return sl.F_hat - damping - twisting + v, {"twisting": twisting, "v": v, "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        return -self.k2 * np.sign(sl.s)
