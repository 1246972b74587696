"""An adaptive-gain sliding mode law: an example of a control law of your own for afsmc.

    F = F_hat - k sat(s / phi) - beta s,      dk/dt = gamma |s|

The switching gain k (N, one per axis) starts at k0 and grows while the arm is off the surface,
so it need not be tuned to the worst uncertainty in advance. Use it in a scenario with
``controller: {type: "my_law:AdaptiveGainSMC"}`` (this file on PYTHONPATH).
"""

from typing import ClassVar

import numpy as np

from afsmc.control import TaskSpaceController
from afsmc.control.base import as_gain_matrix, as_pair
from afsmc.control.spec import LawSpec, Matrix2, PosPair, param


class AdaptiveGainSMCSpec(LawSpec):
    k0: PosPair = param([20.0, 20.0], "N", "initial switching gain", tune=(1.0, 500.0), log=True)
    gamma: PosPair = param([500.0, 500.0], "N s/m", "gain adaptation rate", tune=(1.0, 1e4),
                           log=True)
    phi: PosPair = param([0.01, 0.01], "m/s", "boundary-layer half width", tune=(1e-3, 0.5),
                         log=True)
    beta: Matrix2 = param([[80.0, 0.0], [0.0, 80.0]], "N s/m", "damping gain",
                          tune=(1.0, 1000.0), log=True)


class AdaptiveGainSMC(TaskSpaceController):
    """F = F_hat - k sat(s / phi) - beta s (N, (2,)); adaptive state k (N, (2,))."""

    name = "adaptive_gain_smc"
    Spec = AdaptiveGainSMCSpec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def __init__(self, *, k0, gamma, phi, beta, **common) -> None:
        self.k0, self.gamma = as_pair(k0, "k0"), as_pair(gamma, "gamma")
        self.phi, self.beta = as_pair(phi, "phi"), as_gain_matrix(beta, "beta")
        super().__init__(**common)

    def initial_state(self) -> np.ndarray:
        return self.k0.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ("k_x", "k_y")

    def force(self, sl, model):
        switching = self.state * np.clip(sl.s / self.phi, -1.0, 1.0)
        damping = self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}

    def rate(self, sl) -> np.ndarray:
        return self.gamma * np.abs(sl.s)
