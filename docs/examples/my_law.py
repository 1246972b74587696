"""An adaptive-gain sliding mode law: an example of a control law of your own for afsmc.

    F = F_hat - k sat(s / phi) - beta s,      dk/dt = gamma |s|

The switching gain k (N, one per task axis) starts at k0 and grows while the arm is off the
surface, so it need not be tuned to the worst uncertainty in advance. One class runs on every
arm: on the paper's two-link arm (two task axes) and on any arm from an MJCF (``plant.arm``,
m task axes, the null-space posture term added by the base class for n > m). Each gain is one
number (every axis) or one per task axis, checked against the arm it runs on:

    controller: {type: "my_law:AdaptiveGainSMC"}                     # the paper's arm
    controller: {type: "my_law:AdaptiveGainSMC", k0: [20, 20, 40]}   # a spatial arm

This file on PYTHONPATH.
"""

from typing import ClassVar

import numpy as np

from afsmc.control import TaskSpaceController
from afsmc.control.spec import Gain, GainMatrix, LawSpec, param


class AdaptiveGainSMCSpec(LawSpec):
    k0: Gain = param(20.0, "N", "initial switching gain", tune=(1.0, 500.0), log=True)
    gamma: Gain = param(500.0, "N s/m", "gain adaptation rate", tune=(1.0, 1e4), log=True)
    phi: Gain = param(0.01, "m/s", "boundary-layer half width", tune=(1e-3, 0.5), log=True)
    beta: GainMatrix = param(80.0, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True)


class AdaptiveGainSMC(TaskSpaceController):
    """F = F_hat - k sat(s / phi) - beta s (N, (m,)); adaptive state k (N, (m,))."""

    name = "adaptive_gain_smc"
    Spec = AdaptiveGainSMCSpec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def configure(self, *, k0, gamma, phi, beta) -> None:  # type: ignore[override]
        self.k0, self.gamma = self.per_axis(k0, "k0"), self.per_axis(gamma, "gamma")
        self.phi, self.beta = self.per_axis(phi, "phi"), self.gain_matrix(beta, "beta")

    def initial_state(self) -> np.ndarray:
        return self.k0.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"k_{axis}" for axis in self.axes)

    def force(self, sl, model):
        switching = self.state * np.clip(sl.s / self.phi, -1.0, 1.0)
        damping = self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}

    def rate(self, sl) -> np.ndarray:
        return self.gamma * np.abs(sl.s)
