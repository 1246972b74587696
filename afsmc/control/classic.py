"""Classic baselines: task-space computed torque and super-twisting sliding mode."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController
from afsmc.control.spec import Gain, GainMatrix, LawSpec, param

__all__ = ["ComputedTorque", "SuperTwisting"]


class ComputedTorqueSpec(LawSpec):
    Kp: Gain = param(400.0, "1/s^2", "position gain (w^2; w = 20 rad/s, 70 on the paper's arm)",
                     tune=(10.0, 1e5), log=True, paper=[4900.0, 4900.0])
    Kd: Gain = param(40.0, "1/s", "velocity gain (2 w)", tune=(1.0, 1000.0), log=True,
                     paper=[140.0, 140.0])


class OSCSpec(LawSpec):
    stiffness: Gain = param(150.0, "1/s^2", "kp (robosuite's OSC default, 150)",
                            tune=(1.0, 1e4), log=True)
    damping_ratio: Gain = param(1.0, "-", "kd = 2 damping_ratio sqrt(kp) (1: critical)",
                                tune=(0.1, 4.0))


class SuperTwistingSpec(LawSpec):
    beta: GainMatrix = param(80.0, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True,
                             paper=[[80.0, 0.0], [0.0, 80.0]])
    k1: Gain = param(40.0, "N (m/s)^-1/2", "twisting gain", tune=(1.0, 500.0), log=True,
                     paper=[40.0, 40.0])
    k2: Gain = param(200.0, "N/s", "integral gain", tune=(1.0, 5000.0), log=True,
                     paper=[200.0, 200.0])


class ComputedTorque(TaskSpaceController):
    """Task-space computed torque on the nominal model with PD feedback:

        F = M_x_hat (xdd_d - Kd edot - Kp e) + H_x_hat.

    Kp (1/s^2), Kd (1/s), shape (m,). No robust term: it shows what the model error costs.
    """

    name = "computed_torque"
    Spec = ComputedTorqueSpec
    term_names: ClassVar[tuple[str, ...]] = ("pd",)

    def configure(self, *, Kp, Kd) -> None:  # type: ignore[override]
        self.Kp = self.per_axis(Kp, "Kp")
        self.Kd = self.per_axis(Kd, "Kd")

    def force(self, sl: Sliding, model: NominalModel):
        pd = -self.Kd * sl.edot - self.Kp * sl.e
        return model.M_x @ (sl.xdd_d + pd) + model.H_x, {"pd": pd}


class OSC(TaskSpaceController):
    """Operational-space control as robosuite's ``OSC_POSE`` (and mjctrl's ``opspace.py``):
    a stiffness and a damping in task space, shaped by the nominal task inertia, and the
    nominal model's bias compensated:

        F = M_x_hat (-kp e - kd edot) + H_x_hat.

    kp = ``stiffness`` (1/s^2), kd = 2 ``damping_ratio`` sqrt(kp) (1/s; robosuite's names and
    defaults: 150 and 1, critical damping), shape (m,). Acting through M_x_hat,
    the gains mean the same on every axis of every arm, a pose's turns too. No acceleration
    feedforward (``computed_torque`` adds xdd_d), no robust term: the baseline the users of
    such arms compare against.
    """

    name = "osc"
    Spec = OSCSpec
    term_names: ClassVar[tuple[str, ...]] = ("pd",)

    def configure(self, *, stiffness, damping_ratio) -> None:  # type: ignore[override]
        self.stiffness = self.per_axis(stiffness, "stiffness")
        self.damping_ratio = self.per_axis(damping_ratio, "damping_ratio")
        self.Kp, self.Kd = self.stiffness, 2.0 * self.damping_ratio * np.sqrt(self.stiffness)

    def force(self, sl: Sliding, model: NominalModel):
        pd = -self.Kd * sl.edot - self.Kp * sl.e
        return model.M_x @ pd + model.H_x, {"pd": pd}


class SuperTwisting(TaskSpaceController):
    """Second-order sliding mode (super-twisting algorithm) on the paper's surface s:

        F = F_hat - beta s - k1 |s|^(1/2) sgn(s) + v,   dv/dt = -k2 sgn(s).

    k1 (N (m/s)^-1/2), k2 (N/s), shape (m,); beta (N s/m) (m, m). Adaptive state: v (N), (m,).
    The discontinuity acts on dv/dt only, so F is continuous.
    """

    name = "super_twisting"
    Spec = SuperTwistingSpec
    term_names: ClassVar[tuple[str, ...]] = ("twisting", "v", "damping")

    def configure(self, *, k1, k2, beta) -> None:  # type: ignore[override]
        self.k1 = self.per_axis(k1, "k1")
        self.k2 = self.per_axis(k2, "k2")
        self.beta = self.gain_matrix(beta, "beta")

    def initial_state(self) -> np.ndarray:
        return np.zeros(self.m)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"v_{a}" for a in self.axes)

    def force(self, sl: Sliding, model: NominalModel):
        twisting = self.k1 * np.sqrt(np.abs(sl.s)) * np.sign(sl.s)
        damping = self.beta @ sl.s
        v = self.state.copy()
        return sl.F_hat - damping - twisting + v, {"twisting": twisting, "v": v, "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        return -self.k2 * np.sign(sl.s)
