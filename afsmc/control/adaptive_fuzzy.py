"""The paper's adaptive fuzzy sliding mode controllers, eq. (61) and eq. (80)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.base import (
    NominalModel,
    Sliding,
    TaskSpaceController,
    as_gain_matrix,
    as_pair,
)
from afsmc.control.fuzzy import RuleBase

__all__ = ["AFSMC61", "AFSMC80", "linear_prior"]

AXES = ("x", "y")


def linear_prior(rules: RuleBase, gain) -> np.ndarray:
    """Initial consequents eta_0 (N), shape (2, M): eta_0[i, j] = gain_i c_ij / max_j |c_ij|.

    With it rho starts as a smooth saturation of gain * s over the rule base, i.e. the
    adaptive law starts where the fuzzy SMC ends, and adaptation refines it.
    """
    gain = as_pair(gain, "eta0_gain", positive=False)
    c = rules.centres
    return gain[:, None] * c / np.abs(c).max(axis=1, keepdims=True)


class AFSMC61(TaskSpaceController):
    """Eq. (61): F = F_hat - rho - beta s, rho_i = eta_i^T Psi(s_i) (eq. 59-60).

    One SISO rule base per axis on s_i ("if s is A^m then rho is B^m", eq. 56/58), Gaussian
    terms (eq. 57) with fixed centres/widths on s (m/s), shape (2, M). The paper gives no law
    for (61); docs/paper.md reads it: eta adapts with eq. (77): d eta_i/dt = delta_i s_i Psi(s_i).

    beta (N s/m) (2, 2); delta (N/m) (2,); eta0 (N) (2, M). Adaptive state: eta, (2 M,).
    """

    name = "afsmc61"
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
