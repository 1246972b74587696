"""The sliding-mode family on any arm, per task axis: SMC (19), SMC (36), SMC with a boundary
layer, the fuzzy SMC (47)-(54), super-twisting and AFSMC (61); and ``ARM_LAWS``, the laws
that run on an arm from an MJCF (with AFSMC (80), computed torque and the reconstructed
Shahnazi). Each is its two-link law of the same name with its gains one number
(every axis) or m numbers, on the nominal model of ``afsmc.arm.task_model``; the posture term
and the torque come from ``ArmLaw``.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.arm_laws import (
    AFSMC80Arm,
    AFSMC80ArmSpec,
    ArmLaw,
    ArmLawSpec,
    ComputedTorqueArm,
    Gain,
    GainMatrix,
    NonNegGain,
    gain_matrix,
    per_axis,
)
from afsmc.control.arm_shahnazi import ShahnaziArm
from afsmc.control.base import Sliding
from afsmc.control.fuzzy import smf, zmf
from afsmc.control.spec import Pos, RulesSpec, param

__all__ = ["ARM_LAWS", "AFSMC61Arm", "FSMCArm", "SMC19Arm", "SMC36Arm", "SMCBoundaryArm",
           "SuperTwistingArm"]


class SMC19ArmSpec(ArmLawSpec):
    K: Gain = param(150.0, "N", "switching gain", tune=(1.0, 2000.0), log=True)


class SMC36ArmSpec(SMC19ArmSpec):
    beta: GainMatrix = param(80.0, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True)


class SMCBoundaryArmSpec(SMC36ArmSpec):
    phi: Gain = param(0.05, "m/s", "boundary-layer half width", tune=(1e-3, 1.0), log=True)


class FSMCArmSpec(SMC36ArmSpec):
    half_width: Pos = param(0.5, "m/s", "half width of the Z/S membership functions",
                            tune=(0.01, 2.0), log=True)


class SuperTwistingArmSpec(ArmLawSpec):
    beta: GainMatrix = param(80.0, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True)
    k1: Gain = param(40.0, "N (m/s)^-1/2", "twisting gain", tune=(1.0, 500.0), log=True)
    k2: Gain = param(200.0, "N/s", "integral gain", tune=(1.0, 5000.0), log=True)


class AFSMC61ArmSpec(AFSMC80ArmSpec):
    rules: RulesSpec = param(RulesSpec(count=7, half_range=0.3), "m/s",
                             "Gaussian rule base on s, one per axis: count, half_range")
    Gamma: NonNegGain = param(0.0, "N", "not in eq. (61): ignored")


class SMC19Arm(ArmLaw):
    """F = F_hat - K sgn(s), eq. (19)-(20)."""

    name = "smc19"
    Spec = SMC19ArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("switching",)

    def __init__(self, spec, **common) -> None:
        super().__init__(spec, **common)
        self.K = per_axis(spec.K, self.m, "K")

    def force(self, sl, tm):
        switching = self.K * np.sign(sl.s)
        return sl.F_hat - switching, {"switching": switching}


class SMC36Arm(ArmLaw):
    """F = F_hat - K sgn(s) - beta s, eq. (36)."""

    name = "smc36"
    Spec = SMC36ArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def __init__(self, spec, **common) -> None:
        super().__init__(spec, **common)
        self.K = per_axis(spec.K, self.m, "K")
        self.beta = gain_matrix(spec.beta, self.m, "beta")

    def switching(self, s: np.ndarray) -> np.ndarray:
        return self.K * np.sign(s)

    def force(self, sl, tm):
        switching, damping = self.switching(sl.s), self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}


class SMCBoundaryArm(SMC36Arm):
    """F = F_hat - K sat(s / phi) - beta s."""

    name = "smc_boundary"
    Spec = SMCBoundaryArmSpec

    def __init__(self, spec, **common) -> None:
        super().__init__(spec, **common)
        self.phi = per_axis(spec.phi, self.m, "phi")

    def switching(self, s: np.ndarray) -> np.ndarray:
        return self.K * np.clip(s / self.phi, -1.0, 1.0)


class FSMCArm(SMC36Arm):
    """Eq. (47)-(54) per axis: F = zmf(s) F_p + smf(s) F_n, F_p,n = F_hat -+ K - beta s."""

    name = "fsmc"
    Spec = FSMCArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("F_p", "F_n", "w_p")

    def __init__(self, spec, **common) -> None:
        super().__init__(spec, **common)
        self.half_width = float(spec.half_width)

    def force(self, sl, tm):
        damping = self.beta @ sl.s
        F_p, F_n = sl.F_hat + self.K - damping, sl.F_hat - self.K - damping
        f1, f2 = zmf(sl.s, self.half_width), smf(sl.s, self.half_width)
        return (f1 * F_p + f2 * F_n) / (f1 + f2), {"F_p": F_p, "F_n": F_n,
                                                   "w_p": f1 / (f1 + f2)}


class SuperTwistingArm(ArmLaw):
    """F = F_hat - beta s - k1 |s|^(1/2) sgn(s) + v, dv/dt = -k2 sgn(s). State: v (m,)."""

    name = "super_twisting"
    Spec = SuperTwistingArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("twisting", "v", "damping")

    def __init__(self, spec, *, m: int, **common) -> None:
        self._m = m
        self.k1 = per_axis(spec.k1, m, "k1")
        self.k2 = per_axis(spec.k2, m, "k2")
        self.beta = gain_matrix(spec.beta, m, "beta")
        super().__init__(spec, m=m, **common)

    def initial_state(self) -> np.ndarray:
        return np.zeros(self._m)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"v_{a}" for a in self.axes)

    def force(self, sl, tm):
        twisting = self.k1 * np.sqrt(np.abs(sl.s)) * np.sign(sl.s)
        damping = self.beta @ sl.s
        v = self.state.copy()
        return sl.F_hat - damping - twisting + v, {"twisting": twisting, "v": v,
                                                   "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        return -self.k2 * np.sign(sl.s)


class AFSMC61Arm(AFSMC80Arm):
    """Eq. (61): F = F_hat - rho - beta s, rho = eta^T Psi(s), d eta/dt = delta s Psi(s)."""

    name = "afsmc61"
    Spec = AFSMC61ArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "damping")

    def force(self, sl, tm):
        F, terms = super().force(sl, tm)
        return F + terms["robust"], {"rho": terms["rho"], "damping": terms["damping"]}


#: the built-in laws that run on any arm, by the name a scenario gives (a user's own:
#: ``afsmc.control.registry.resolve_arm_law``)
ARM_LAWS: dict[str, type[ArmLaw]] = {cls.name: cls for cls in (
    SMC19Arm, SMC36Arm, FSMCArm, AFSMC61Arm, AFSMC80Arm, ShahnaziArm, SMCBoundaryArm,
    ComputedTorqueArm, SuperTwistingArm)}
