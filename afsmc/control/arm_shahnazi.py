"""The (reconstructed) Shahnazi AFSMC on any arm, per task axis: ``afsmc.control.shahnazi``'s
equations with its gains one number or m numbers (see that module: NOT the original [38]).

    F = F_hat - beta s - rho(s; eta, c, zeta) - (kP s + kI z),   dz/dt = s,

consequents, premise centres and widths and the PI gains adapted by the same gradient rule,
with projection zeta >= zeta_min, kP, kI >= 0. State: [eta, c, zeta (m x M each), kP, kI, z].
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from afsmc.control.arm_laws import (
    AFSMC80ArmSpec,
    ArmLaw,
    NonNegGain,
    gain_matrix,
    initial_consequents,
    per_axis,
)
from afsmc.control.base import ControlOutput, Sliding
from afsmc.control.fuzzy import RuleBase, normalized_basis, term_names
from afsmc.control.shahnazi import premise_rates
from afsmc.control.spec import Pos, param

if TYPE_CHECKING:  # MuJoCo's model: a law only reads its numbers
    from afsmc.arm.task_model import TaskModel

__all__ = ["ShahnaziArm", "ShahnaziArmSpec"]


class ShahnaziArmSpec(AFSMC80ArmSpec):
    delta_c: NonNegGain = param(0.01, "(m/s)^2/(N m/s)", "premise centre rate",
                                tune=(1e-4, 1.0), log=True)
    delta_w: NonNegGain = param(0.01, "(m/s)^2/(N m/s)", "premise width rate",
                                tune=(1e-4, 1.0), log=True)
    kP0: NonNegGain = param(0.0, "N s/m", "initial proportional gain")
    kI0: NonNegGain = param(0.0, "N/m", "initial integral gain")
    gamma_p: NonNegGain = param(100.0, "N/m^2", "proportional gain rate", tune=(1.0, 1e4),
                                log=True)
    gamma_i: NonNegGain = param(100.0, "N/m^2", "integral gain rate", tune=(1.0, 1e4),
                                log=True)
    zeta_min: Pos = param(0.02, "m/s", "smallest premise width", tune=(0.005, 0.2), log=True)


class ShahnaziArm(ArmLaw):
    """Reconstructed Shahnazi AFSMC in m task axes (not the original equations)."""

    name = "shahnazi"
    Spec = ShahnaziArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "pi", "damping")

    def __init__(self, spec: ShahnaziArmSpec, *, m: int, **common) -> None:  # type: ignore[override]
        r = spec.rules
        rules = RuleBase.uniform(m, term_names(r.count), r.half_range)
        self.M, self.terms, self._m = rules.size, rules.terms, m
        c = rules.centres
        eta0 = initial_consequents(spec.eta0_gain, c, m)
        self.beta = gain_matrix(spec.beta, m, "beta")
        self.delta = per_axis(spec.delta, m, "delta")
        self.delta_c = per_axis(spec.delta_c, m, "delta_c")
        self.delta_w = per_axis(spec.delta_w, m, "delta_w")
        self.gamma_p = per_axis(spec.gamma_p, m, "gamma_p")
        self.gamma_i = per_axis(spec.gamma_i, m, "gamma_i")
        self.zeta_min = float(spec.zeta_min)
        self._init = np.concatenate([eta0.ravel(), c.ravel(), rules.widths.ravel(),
                                     per_axis(spec.kP0, m, "kP0"),
                                     per_axis(spec.kI0, m, "kI0"), np.zeros(m)])
        self._cache: tuple[np.ndarray, np.ndarray] | None = None
        super().__init__(spec, m=m, **common)

    def initial_state(self) -> np.ndarray:
        return self._init.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        labels = [f"{part}_{a}_{t}" for part in ("eta", "c", "zeta") for a in self.axes
                  for t in self.terms]
        return tuple(labels + [f"{p}_{a}" for p in ("kP", "kI", "z") for a in self.axes])

    def _split(self):
        n, m, st = self._m * self.M, self._m, self.state
        shape = (m, self.M)
        return (st[:n].reshape(shape), st[n:2 * n].reshape(shape),
                st[2 * n:3 * n].reshape(shape), st[3 * n:3 * n + m],
                st[3 * n + m:3 * n + 2 * m], st[3 * n + 2 * m:3 * n + 3 * m])

    def force(self, sl, tm):
        eta, c, zeta, kP, kI, z = self._split()
        psi = normalized_basis(sl.s, c, zeta)
        rho = (eta * psi).sum(axis=1)
        pi = kP * sl.s + kI * z
        damping = self.beta @ sl.s
        self._cache = (psi, rho)
        return sl.F_hat - damping - rho - pi, {"rho": rho, "pi": pi, "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        eta, c, zeta, _, _, z = self._split()
        psi, rho = self._cache  # type: ignore[misc]
        d_eta, d_c, d_zeta = premise_rates(sl.s, eta, c, zeta, psi, rho, self.delta,
                                           self.delta_c, self.delta_w)
        return np.concatenate([d_eta.ravel(), d_c.ravel(), d_zeta.ravel(),
                               self.gamma_p * sl.s * sl.s, self.gamma_i * sl.s * z, sl.s])

    def step(self, tm: TaskModel, **kwargs) -> ControlOutput:
        out = super().step(tm, **kwargs)
        n, m = self._m * self.M, self._m
        self.state[2 * n:3 * n] = np.maximum(self.state[2 * n:3 * n], self.zeta_min)
        self.state[3 * n:3 * n + 2 * m] = np.maximum(self.state[3 * n:3 * n + 2 * m], 0.0)
        return out
