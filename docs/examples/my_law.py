"""An adaptive-gain sliding mode law: an example of a control law of your own for afsmc.

    F = F_hat - k sat(s / phi) - beta s,      dk/dt = gamma |s|

The switching gain k (N, one per axis) starts at k0 and grows while the arm is off the surface,
so it need not be tuned to the worst uncertainty in advance. The law is written once
(``adaptive_gain_force``, ``adaptive_gain_rate``) and declared twice, once per kind of arm:

- ``AdaptiveGainSMC`` on the paper's two-link arm (a ``TaskSpaceController``, two axes):
  ``controller: {type: "my_law:AdaptiveGainSMC"}``;
- ``AdaptiveGainArm`` on an arm from an MJCF (``plant.arm``: an ``ArmLaw``, m task axes, the
  gains one number or m numbers, the null-space posture term added by ``ArmLaw``):
  ``controller: {type: "my_law:AdaptiveGainArm", k0: [20, 20, 40]}``.

This file on PYTHONPATH; each arm refuses the other's class, naming ``controller.type``.
"""

from typing import ClassVar

import numpy as np

from afsmc.control import TaskSpaceController
from afsmc.control.arm_laws import ArmLaw, ArmLawSpec, Gain, GainMatrix, gain_matrix, per_axis
from afsmc.control.base import as_gain_matrix, as_pair
from afsmc.control.spec import LawSpec, Matrix2, PosPair, param

K0, GAMMA, PHI, BETA = 20.0, 500.0, 0.01, 80.0  # N, N s/m, m/s, N s/m: the defaults of both


def adaptive_gain_force(sl, k: np.ndarray, phi: np.ndarray, beta: np.ndarray):
    """F = F_hat - k sat(s / phi) - beta s and its terms, in as many axes as ``sl.s`` has."""
    switching = k * np.clip(sl.s / phi, -1.0, 1.0)
    damping = beta @ sl.s
    return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}


def adaptive_gain_rate(sl, gamma: np.ndarray) -> np.ndarray:
    """dk/dt = gamma |s|."""
    return gamma * np.abs(sl.s)


class AdaptiveGainSMCSpec(LawSpec):
    k0: PosPair = param([K0, K0], "N", "initial switching gain", tune=(1.0, 500.0), log=True)
    gamma: PosPair = param([GAMMA, GAMMA], "N s/m", "gain adaptation rate", tune=(1.0, 1e4),
                           log=True)
    phi: PosPair = param([PHI, PHI], "m/s", "boundary-layer half width", tune=(1e-3, 0.5),
                         log=True)
    beta: Matrix2 = param([[BETA, 0.0], [0.0, BETA]], "N s/m", "damping gain",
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
        return adaptive_gain_force(sl, self.state, self.phi, self.beta)

    def rate(self, sl) -> np.ndarray:
        return adaptive_gain_rate(sl, self.gamma)


class AdaptiveGainArmSpec(ArmLawSpec):
    k0: Gain = param(K0, "N", "initial switching gain", tune=(1.0, 500.0), log=True)
    gamma: Gain = param(GAMMA, "N s/m", "gain adaptation rate", tune=(1.0, 1e4), log=True)
    phi: Gain = param(PHI, "m/s", "boundary-layer half width", tune=(1e-3, 0.5), log=True)
    beta: GainMatrix = param(BETA, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True)


class AdaptiveGainArm(ArmLaw):
    """F = F_hat - k sat(s / phi) - beta s (N, (m,)); adaptive state k (N, (m,))."""

    name = "adaptive_gain_smc"
    Spec = AdaptiveGainArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def __init__(self, spec: AdaptiveGainArmSpec, *, m: int, **common) -> None:
        self.k0, self.gamma = per_axis(spec.k0, m, "k0"), per_axis(spec.gamma, m, "gamma")
        self.phi, self.beta = per_axis(spec.phi, m, "phi"), gain_matrix(spec.beta, m, "beta")
        super().__init__(spec, m=m, **common)  # after the gains: it takes initial_state()

    def initial_state(self) -> np.ndarray:
        return self.k0.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"k_{axis}" for axis in self.axes)

    def force(self, sl, tm):
        return adaptive_gain_force(sl, self.state, self.phi, self.beta)

    def rate(self, sl) -> np.ndarray:
        return adaptive_gain_rate(sl, self.gamma)
