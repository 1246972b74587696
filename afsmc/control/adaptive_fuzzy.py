"""The paper's adaptive fuzzy sliding mode controllers, eq. (61) and eq. (80)."""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np

from afsmc.control.base import (
    NominalModel,
    Sliding,
    TaskSpaceController,
    as_gain_matrix,
    as_pair,
)
from afsmc.control.fuzzy import RuleBase
from afsmc.control.spec import (
    Finite,
    LawSpec,
    Matrix2,
    NonNegPair,
    Pos,
    RulesSpec,
    param,
)

__all__ = ["AFSMC61", "AFSMC80", "AFSMC61Spec", "AFSMC80Spec", "fuzzy_gains", "linear_prior"]

AXES = ("x", "y")


def linear_prior(rules: RuleBase, gain) -> np.ndarray:
    """Initial consequents eta_0 (N), shape (2, M): eta_0[i, j] = gain_i c_ij / max_j |c_ij|.

    With it rho starts as a smooth saturation of gain * s over the rule base, i.e. the
    adaptive law starts where the fuzzy SMC ends, and adaptation refines it.
    """
    gain = as_pair(gain, "eta0_gain", positive=False)
    c = rules.centres
    return gain[:, None] * c / np.abs(c).max(axis=1, keepdims=True)


class FuzzyLawSpec(LawSpec):
    """What the adaptive fuzzy laws share: damping, the rule base, the consequents' rate and
    initial value."""

    beta: Matrix2 = param([[80.0, 0.0], [0.0, 80.0]], "N s/m", "damping gain (Table 2)",
                          tune=(1.0, 1000.0), log=True)
    rules: RulesSpec = param(RulesSpec(count=5, half_range=0.2), "m/s",
                             "Gaussian rule base on s: count, half_range (or centres, widths)")
    delta: NonNegPair = param([2000.0, 2000.0], "N/m", "consequent adaptation rate, eq. (77)",
                              tune=(10.0, 1e5), log=True)
    eta0_gain: NonNegPair = param([170.0, 150.0], "N", "initial consequents eta_j = gain c_j / "
                                  "max|c|", tune=(1.0, 2000.0), log=True)


class AFSMC61Spec(FuzzyLawSpec):
    rules: RulesSpec = param(RulesSpec(count=7, half_range=0.3), "m/s",
                             "Gaussian rule base on s: count, half_range (or centres, widths)")
    eta0: list[list[Finite]] | None = param(None, "N", "explicit initial consequents (2 x M)")


class AFSMC80Spec(AFSMC61Spec):
    rules: RulesSpec = param(RulesSpec(count=5, half_range=0.2), "m/s",
                             "Gaussian rule base on s: count, half_range (or centres, widths)")
    Gamma: NonNegPair = param([2.0, 2.0], "N", "robust gain of eq. (80)", tune=(0.1, 100.0),
                              log=True)
    gamma_mode: Literal["sign", "tanh"] = param("sign", "", "robust term: Gamma sgn(s) (eq. 79) "
                                                "or Gamma tanh(s / gamma_width)")
    gamma_width: Pos = param(0.01, "m/s", "width of tanh for gamma_mode tanh",
                             tune=(1e-3, 0.5), log=True)


def fuzzy_gains(spec: AFSMC61Spec) -> dict:
    """``rules`` and ``eta0`` of a spec as the law takes them: a RuleBase, and the explicit
    consequents or the linear prior ``eta0_gain`` c / max|c|."""
    rules = RuleBase.from_spec(spec.rules)
    eta0 = (np.asarray(spec.eta0, dtype=float) if spec.eta0 is not None
            else linear_prior(rules, spec.eta0_gain))
    return {"rules": rules, "eta0": eta0}


class AFSMC61(TaskSpaceController):
    """Eq. (61): F = F_hat - rho - beta s, rho_i = eta_i^T Psi(s_i) (eq. 59-60).

    One SISO rule base per axis on s_i ("if s is A^m then rho is B^m", eq. 56/58), Gaussian
    terms (eq. 57) with fixed centres/widths on s (m/s), shape (2, M). The paper gives no law
    for (61); docs/paper.md reads it: eta adapts with eq. (77): d eta_i/dt = delta_i s_i Psi(s_i).

    beta (N s/m) (2, 2); delta (N/m) (2,); eta0 (N) (2, M). Adaptive state: eta, (2 M,).
    """

    name = "afsmc61"
    Spec = AFSMC61Spec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "damping")

    def __init__(self, *, beta, rules: RuleBase, delta, eta0, **common) -> None:
        self.beta = as_gain_matrix(beta, "beta")
        self.rules = rules
        self.delta = as_pair(delta, "delta", positive=False)
        eta0 = np.asarray(eta0, dtype=float)
        if eta0.shape != rules.centres.shape or not np.all(np.isfinite(eta0)):
            raise ValueError(f"eta0: must be finite, shape {rules.centres.shape}")
        self._eta0 = eta0.copy()
        self._psi = np.zeros_like(eta0)
        super().__init__(**common)

    @classmethod
    def from_spec(cls, spec, *, nominal, dt, nominal_payload=None):  # type: ignore[override]
        gains = spec.model_dump(exclude={"type", "lam", "feedback", "rules", "eta0",
                                         "eta0_gain"})
        return cls(nominal=nominal, lam=spec.lam, dt=dt, nominal_payload=nominal_payload,
                   **gains, **fuzzy_gains(spec))

    @property
    def fuzzy_rules(self) -> int:  # type: ignore[override]
        return self.rules.size

    def initial_state(self) -> np.ndarray:
        return self._eta0.ravel().copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"eta_{a}_{t}" for a in AXES for t in self.rules.terms)

    @property
    def eta(self) -> np.ndarray:
        """Consequent parameters (N), shape (2, M): a view of the adaptive state."""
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
    Gamma (N) (2,); gamma_width (m/s). The paper reduces the rule base to 5 terms (Fig. 11).
    """

    name = "afsmc80"
    Spec = AFSMC80Spec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "robust", "damping")

    def __init__(
        self, *, Gamma, gamma_mode: str = "sign", gamma_width: float = 0.01, **kwargs
    ) -> None:
        self.Gamma = as_pair(Gamma, "Gamma", positive=False)
        if gamma_mode not in ("sign", "tanh"):
            raise ValueError("gamma_mode: must be 'sign' or 'tanh'")
        if not gamma_width > 0:
            raise ValueError("gamma_width: must be > 0")
        self.gamma_mode = gamma_mode
        self.gamma_width = float(gamma_width)
        super().__init__(**kwargs)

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
