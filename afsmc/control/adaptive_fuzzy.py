"""The paper's adaptive fuzzy sliding mode controllers, eq. (61) and eq. (80)."""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController, per_axis
from afsmc.control.fuzzy import RuleBase
from afsmc.control.spec import (
    Finite,
    GainMatrix,
    LawSpec,
    NonNegGain,
    Pos,
    RulesSpec,
    param,
)

__all__ = ["AFSMC61", "AFSMC80", "AFSMC61Spec", "AFSMC80Spec", "FuzzyLawSpec", "linear_prior",
           "rule_base"]


def linear_prior(rules: RuleBase, gain) -> np.ndarray:
    """Initial consequents eta_0 (N), shape (m, M): eta_0[i, j] = gain_i c_ij / max_j |c_ij|
    (``gain``: one number or m).

    With it rho starts as a smooth saturation of gain * s over the rule base, i.e. the
    adaptive law starts where the fuzzy SMC ends, and adaptation refines it.
    """
    c = rules.centres
    gain = per_axis(gain, c.shape[0], "eta0_gain", positive=False)
    return gain[:, None] * c / np.abs(c).max(axis=1, keepdims=True)


def rule_base(rules: RuleBase | RulesSpec | dict[str, Any], m: int) -> RuleBase:
    """A law's rule base, one per task axis, from a ``RuleBase`` or a ``rules`` section."""
    if isinstance(rules, RuleBase):
        if rules.centres.shape[0] != m:
            raise ValueError(f"rules: give one rule base or {m} (one per task axis)")
        return rules
    # a dict is a validated Spec's dump: RuleBase checks the shapes and signs
    spec = rules if isinstance(rules, RulesSpec) else RulesSpec.model_construct(**rules)
    return RuleBase.from_spec(spec, m)


class FuzzyLawSpec(LawSpec):
    """What the adaptive fuzzy laws share: damping, the rule base, the consequents' rate and
    initial value."""

    beta: GainMatrix = param(80.0, "N s/m", "damping gain (Table 2)", tune=(1.0, 1000.0),
                             log=True, paper=[[80.0, 0.0], [0.0, 80.0]])
    rules: RulesSpec = param(RulesSpec(count=5, half_range=0.2), "m/s",
                             "Gaussian rule base on s, one per axis: count, half_range (or "
                             "centres, widths)")
    delta: NonNegGain = param(2000.0, "N/m", "consequent adaptation rate, eq. (77)",
                              tune=(10.0, 1e5), log=True, paper=[2000.0, 2000.0])
    eta0_gain: NonNegGain = param(150.0, "N", "initial consequents eta_j = gain c_j / max|c|",
                                  tune=(1.0, 2000.0), log=True, paper=[170.0, 150.0])


class AFSMC61Spec(FuzzyLawSpec):
    rules: RulesSpec = param(RulesSpec(count=7, half_range=0.3), "m/s",
                             "Gaussian rule base on s, one per axis: count, half_range (or "
                             "centres, widths)")
    eta0: list[list[Finite]] | None = param(None, "N", "explicit initial consequents (m x M)")


class AFSMC80Spec(AFSMC61Spec):
    rules: RulesSpec = param(RulesSpec(count=5, half_range=0.2), "m/s",
                             "Gaussian rule base on s, one per axis: count, half_range (or "
                             "centres, widths)")
    Gamma: NonNegGain = param(2.0, "N", "robust gain of eq. (80)", tune=(0.1, 100.0), log=True,
                              paper=[2.0, 2.0])
    gamma_mode: Literal["sign", "tanh"] = param("sign", "", "robust term: Gamma sgn(s) (eq. 79) "
                                                "or Gamma tanh(s / gamma_width)")
    gamma_width: Pos = param(0.01, "m/s", "width of tanh for gamma_mode tanh",
                             tune=(1e-3, 0.5), log=True)


class AFSMC61(TaskSpaceController):
    """Eq. (61): F = F_hat - rho - beta s, rho_i = eta_i^T Psi(s_i) (eq. 59-60).

    One SISO rule base per axis on s_i ("if s is A^m then rho is B^m", eq. 56/58), Gaussian
    terms (eq. 57) with fixed centres/widths on s (m/s), shape (m, M). The paper gives no law
    for (61); we read it as eta adapting with eq. (77): d eta_i/dt = delta_i s_i Psi(s_i).

    beta (N s/m) (m, m); delta (N/m) (m,); eta0 (N) (m, M), or the linear prior of
    ``eta0_gain`` (N) (m,). Adaptive state: eta, (m M,).
    """

    name = "afsmc61"
    Spec = AFSMC61Spec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "damping")

    def configure(self, *, beta, rules, delta, eta0=None, eta0_gain=None) -> None:  # type: ignore[override]
        self.beta = self.gain_matrix(beta, "beta")
        self.rules = rule_base(rules, self.m)
        self.delta = self.per_axis(delta, "delta", positive=False)
        if eta0 is None:
            if eta0_gain is None:
                raise ValueError("eta0: give eta0 or eta0_gain")
            eta0 = linear_prior(self.rules, eta0_gain)
        eta0 = np.asarray(eta0, dtype=float)
        if eta0.shape != self.rules.centres.shape or not np.all(np.isfinite(eta0)):
            raise ValueError(f"eta0: must be finite, shape {self.rules.centres.shape}")
        self._eta0 = eta0.copy()
        self._psi = np.zeros_like(eta0)

    @property
    def fuzzy_rules(self) -> int:  # type: ignore[override]
        return self.rules.size

    def initial_state(self) -> np.ndarray:
        return self._eta0.ravel().copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"eta_{a}_{t}" for a in self.axes for t in self.rules.terms)

    @property
    def eta(self) -> np.ndarray:
        """Consequent parameters (N), shape (m, M): a view of the adaptive state."""
        return self.state.reshape(self.rules.centres.shape)

    def rho(self, s: np.ndarray) -> np.ndarray:
        """Fuzzy gain rho = eta^T Psi(s) per axis (N), eq. (59); caches Psi for ``rate``."""
        self._psi = self.rules.basis(s)
        return (self.eta * self._psi).sum(axis=1)

    def force(self, sl: Sliding, model: NominalModel):
        rho = self.rho(sl.s)
        damping = self.beta @ sl.s
        return sl.F_hat - rho - damping, {"rho": rho, "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        """Eq. (77): d eta_i/dt = delta_i s_i Psi(s_i)."""
        return (self.delta[:, None] * sl.s[:, None] * self._psi).ravel()


class AFSMC80(AFSMC61):
    """Eq. (80): F = F_hat - Gamma - rho - beta s, rho = eta^T Psi(s), d eta/dt = delta s Psi(s).

    The proof (79) treats the robust term as Gamma_i sgn(s_i) (``gamma_mode="sign"``, default);
    ``gamma_mode="tanh"`` uses Gamma_i tanh(s_i / gamma_width) instead (smooth, no chattering).
    Gamma (N) (m,); gamma_width (m/s). The paper reduces the rule base to 5 terms (Fig. 11).
    """

    name = "afsmc80"
    Spec = AFSMC80Spec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "robust", "damping")

    def configure(self, *, Gamma, gamma_mode: str = "sign",  # type: ignore[override]
                  gamma_width: float = 0.01, **fuzzy) -> None:
        self.Gamma = self.per_axis(Gamma, "Gamma", positive=False)
        if gamma_mode not in ("sign", "tanh"):
            raise ValueError("gamma_mode: must be 'sign' or 'tanh'")
        if not gamma_width > 0:
            raise ValueError("gamma_width: must be > 0")
        self.gamma_mode = gamma_mode
        self.gamma_width = float(gamma_width)
        super().configure(**fuzzy)

    def robust(self, s: np.ndarray) -> np.ndarray:
        """The Gamma term: Gamma sgn(s) (eq. 79) or Gamma tanh(s / width)."""
        if self.gamma_mode == "sign":
            return self.Gamma * np.sign(s)
        return self.Gamma * np.tanh(s / self.gamma_width)

    def force(self, sl: Sliding, model: NominalModel):
        rho = self.rho(sl.s)
        robust = self.robust(sl.s)
        damping = self.beta @ sl.s
        F = sl.F_hat - robust - rho - damping
        return F, {"rho": rho, "robust": robust, "damping": damping}
