"""A RECONSTRUCTION of Shahnazi's AFSMC (the paper's reference [38]); not the original.

The paper describes [38] only as "a direct AFSMC controller mixing a PI control, sliding mode
control and fuzzy logic, which adapts online the parameters of the premise and sequel parts of
the fuzzy rules" with "many adaptation laws". Its equations are not in the paper and no public
copy was at hand, so this module builds the closest structure that description admits, with the
same gradient rule as eq. (77) applied to every adapted parameter theta:
d theta/dt = rate_theta * s * d rho_total / d theta.

Per axis i (M Gaussian rules on s_i):

    F = F_hat - beta s - rho(s; eta, c, zeta) - (kP s + kI z),   dz/dt = s
    d eta_j/dt  = delta   s Psi_j                                  (consequents, as eq. 77)
    d c_j/dt    = delta_c s (eta_j - rho) Psi_j 2 (s - c_j) / zeta_j^2       (premise centres)
    d zeta_j/dt = delta_w s (eta_j - rho) Psi_j 2 (s - c_j)^2 / zeta_j^3     (premise widths)
    d kP/dt     = gamma_p s^2,   d kI/dt = gamma_i s z                       (adaptive PI)

with projection: zeta_j >= zeta_min, kP, kI >= 0. It adapts 3 M + 2 parameters per axis
(plus the PI integrator z), against M for eq. (80): the cost the paper attributes to [38].
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.adaptive_fuzzy import FuzzyLawSpec, linear_prior
from afsmc.control.base import (
    NominalModel,
    Sliding,
    TaskSpaceController,
    as_gain_matrix,
    as_pair,
)
from afsmc.control.fuzzy import RuleBase, normalized_basis
from afsmc.control.spec import NonNegPair, Pos, param

__all__ = ["Shahnazi", "ShahnaziSpec"]

AXES = ("x", "y")



def premise_rates(s: np.ndarray, eta: np.ndarray, c: np.ndarray, zeta: np.ndarray,
                  psi: np.ndarray, rho: np.ndarray, delta: np.ndarray, delta_c: np.ndarray,
                  delta_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rates of the consequents ``eta``, centres ``c`` and widths ``zeta`` (each (m, M))
    of the adapted Gaussian premise, the gradient of s * rho with rho = sum(eta * psi):
    one definition for the paper arm's law and the m-axis one. ``s``, ``rho``: (m,);
    ``delta*``: (m,) rates per axis."""
    s2 = s[:, None]
    d = s2 - c
    common = (eta - rho[:, None]) * psi
    d_eta = delta[:, None] * s2 * psi
    d_c = delta_c[:, None] * s2 * common * 2.0 * d / zeta**2
    d_zeta = delta_w[:, None] * s2 * common * 2.0 * d * d / zeta**3
    return d_eta, d_c, d_zeta

class ShahnaziSpec(FuzzyLawSpec):
    delta_c: NonNegPair = param([0.01, 0.01], "(m/s)^2/(N m/s)", "premise centre rate",
                                tune=(1e-4, 1.0), log=True)
    delta_w: NonNegPair = param([0.01, 0.01], "(m/s)^2/(N m/s)", "premise width rate",
                                tune=(1e-4, 1.0), log=True)
    kP0: NonNegPair = param([0.0, 0.0], "N s/m", "initial proportional gain")
    kI0: NonNegPair = param([0.0, 0.0], "N/m", "initial integral gain")
    gamma_p: NonNegPair = param([100.0, 100.0], "N/m^2", "proportional gain rate",
                                tune=(1.0, 1e4), log=True)
    gamma_i: NonNegPair = param([100.0, 100.0], "N/m^2", "integral gain rate",
                                tune=(1.0, 1e4), log=True)
    zeta_min: Pos = param(0.02, "m/s", "smallest premise width", tune=(0.005, 0.2), log=True)


class Shahnazi(TaskSpaceController):
    """Reconstructed Shahnazi AFSMC [38] (see the module docstring: NOT the original equations).

    beta (N s/m) (2, 2); rules: initial premise (centres, widths in m/s) (2, M); eta0 (N) (2, M);
    delta (N/m), delta_c, delta_w (adaptation rates of consequents, centres, widths);
    kP0 (N s/m), kI0 (N/m): initial PI gains; gamma_p, gamma_i: their adaptation rates;
    zeta_min (m/s): smallest width. State: [eta, c, zeta, kP, kI, z], (6 M + 6,) in all.
    """

    name = "shahnazi"
    Spec = ShahnaziSpec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "pi", "damping")

    def __init__(
        self,
        *,
        beta,
        rules: RuleBase,
        eta0,
        delta,
        delta_c,
        delta_w,
        kP0,
        kI0,
        gamma_p,
        gamma_i,
        zeta_min: float,
        **common,
    ) -> None:
        self.beta = as_gain_matrix(beta, "beta")
        self.M = rules.size
        self.terms = rules.terms
        self.delta = as_pair(delta, "delta", positive=False)
        self.delta_c = as_pair(delta_c, "delta_c", positive=False)
        self.delta_w = as_pair(delta_w, "delta_w", positive=False)
        self.gamma_p = as_pair(gamma_p, "gamma_p", positive=False)
        self.gamma_i = as_pair(gamma_i, "gamma_i", positive=False)
        if not zeta_min > 0:
            raise ValueError("zeta_min: must be > 0")
        self.zeta_min = float(zeta_min)
        eta0 = np.asarray(eta0, dtype=float)
        if eta0.shape != rules.centres.shape:
            raise ValueError(f"eta0: must have shape {rules.centres.shape}")
        self._init = np.concatenate(
            [
                eta0.ravel(),
                rules.centres.ravel(),
                rules.widths.ravel(),
                as_pair(kP0, "kP0", positive=False),
                as_pair(kI0, "kI0", positive=False),
                np.zeros(2),
            ]
        )
        self._cache: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        super().__init__(**common)

    @classmethod
    def from_spec(cls, spec, *, nominal, dt, nominal_payload=None):  # type: ignore[override]
        rules = RuleBase.from_spec(spec.rules)
        gains = spec.model_dump(exclude={"type", "lam", "feedback", "rules", "eta0_gain"})
        return cls(nominal=nominal, lam=spec.lam, dt=dt, nominal_payload=nominal_payload,
                   rules=rules, eta0=linear_prior(rules, spec.eta0_gain), **gains)

    fuzzy_rules = property(lambda self: self.M)  # type: ignore[assignment]

    def initial_state(self) -> np.ndarray:
        return self._init.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        labels = []
        for part in ("eta", "c", "zeta"):
            labels += [f"{part}_{a}_{t}" for a in AXES for t in self.terms]
        labels += [f"kP_{a}" for a in AXES] + [f"kI_{a}" for a in AXES]
        labels += [f"z_{a}" for a in AXES]
        return tuple(labels)

    @property
    def adaptive_parameters(self) -> int:
        return self.state.size - 2  # z is the PI integrator, not an adapted parameter

    def _split(self):
        n = 2 * self.M
        st = self.state
        shape = (2, self.M)
        return (
            st[:n].reshape(shape),
            st[n : 2 * n].reshape(shape),
            st[2 * n : 3 * n].reshape(shape),
            st[3 * n : 3 * n + 2],
            st[3 * n + 2 : 3 * n + 4],
            st[3 * n + 4 : 3 * n + 6],
        )

    def force(self, sl: Sliding, model: NominalModel):
        eta, c, zeta, kP, kI, z = self._split()
        psi = normalized_basis(sl.s, c, zeta)  # eq. (60) with the adapted premise (c, zeta)
        rho = (eta * psi).sum(axis=1)
        pi = kP * sl.s + kI * z
        damping = self.beta @ sl.s
        self._cache = (psi, rho, c)
        return sl.F_hat - damping - rho - pi, {"rho": rho, "pi": pi, "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        eta, c, zeta, _, _, z = self._split()
        psi, rho, _ = self._cache  # type: ignore[misc]
        d_eta, d_c, d_zeta = premise_rates(sl.s, eta, c, zeta, psi, rho, self.delta,
                                           self.delta_c, self.delta_w)
        d_kP = self.gamma_p * sl.s * sl.s
        d_kI = self.gamma_i * sl.s * z
        return np.concatenate([d_eta.ravel(), d_c.ravel(), d_zeta.ravel(), d_kP, d_kI, sl.s])

    def step(self, **kwargs):
        out = super().step(**kwargs)
        # projection: widths stay >= zeta_min, PI gains stay >= 0
        n = 2 * self.M
        self.state[2 * n : 3 * n] = np.maximum(self.state[2 * n : 3 * n], self.zeta_min)
        self.state[3 * n : 3 * n + 4] = np.maximum(self.state[3 * n : 3 * n + 4], 0.0)
        return out
