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

from afsmc.control.adaptive_fuzzy import FuzzyLawSpec, linear_prior, rule_base
from afsmc.control.base import NominalModel, Sliding, TaskSpaceController
from afsmc.control.fuzzy import normalized_basis
from afsmc.control.spec import NonNegGain, Pos, param

__all__ = ["Shahnazi", "ShahnaziSpec", "premise_rates"]


def premise_rates(s: np.ndarray, eta: np.ndarray, c: np.ndarray, zeta: np.ndarray,
                  psi: np.ndarray, rho: np.ndarray, delta: np.ndarray, delta_c: np.ndarray,
                  delta_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rates of the consequents ``eta``, centres ``c`` and widths ``zeta`` (each (m, M))
    of the adapted Gaussian premise, the gradient of s * rho with rho = sum(eta * psi).
    ``s``, ``rho``: (m,); ``delta*``: (m,) rates per axis."""
    s2 = s[:, None]
    d = s2 - c
    common = (eta - rho[:, None]) * psi
    d_eta = delta[:, None] * s2 * psi
    d_c = delta_c[:, None] * s2 * common * 2.0 * d / zeta**2
    d_zeta = delta_w[:, None] * s2 * common * 2.0 * d * d / zeta**3
    return d_eta, d_c, d_zeta


class ShahnaziSpec(FuzzyLawSpec):
    delta_c: NonNegGain = param(0.01, "(m/s)^2/(N m/s)", "premise centre rate",
                                tune=(1e-4, 1.0), log=True, paper=[0.01, 0.01])
    delta_w: NonNegGain = param(0.01, "(m/s)^2/(N m/s)", "premise width rate",
                                tune=(1e-4, 1.0), log=True, paper=[0.01, 0.01])
    kP0: NonNegGain = param(0.0, "N s/m", "initial proportional gain", paper=[0.0, 0.0])
    kI0: NonNegGain = param(0.0, "N/m", "initial integral gain", paper=[0.0, 0.0])
    gamma_p: NonNegGain = param(100.0, "N/m^2", "proportional gain rate", tune=(1.0, 1e4),
                                log=True, paper=[100.0, 100.0])
    gamma_i: NonNegGain = param(100.0, "N/m^2", "integral gain rate", tune=(1.0, 1e4),
                                log=True, paper=[100.0, 100.0])
    zeta_min: Pos = param(0.02, "m/s", "smallest premise width", tune=(0.005, 0.2), log=True)


class Shahnazi(TaskSpaceController):
    """Reconstructed Shahnazi AFSMC [38] (see the module docstring: NOT the original equations).

    beta (N s/m) (m, m); rules: initial premise (centres, widths in m/s) (m, M); eta0 (N)
    (m, M), or the linear prior of ``eta0_gain``; delta (N/m), delta_c, delta_w (adaptation
    rates of consequents, centres, widths); kP0 (N s/m), kI0 (N/m): initial PI gains; gamma_p,
    gamma_i: their adaptation rates; zeta_min (m/s): smallest width. State: [eta, c, zeta, kP,
    kI, z], (3 m M + 3 m,) in all.
    """

    name = "shahnazi"
    Spec = ShahnaziSpec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "pi", "damping")

    def configure(  # type: ignore[override]
            self, *, beta, rules, delta, delta_c, delta_w, kP0, kI0, gamma_p, gamma_i,
            zeta_min: float, eta0=None, eta0_gain=None) -> None:
        rules = rule_base(rules, self.m)
        self.beta = self.gain_matrix(beta, "beta")
        self.M = rules.size
        self.terms = rules.terms
        self.delta = self.per_axis(delta, "delta", positive=False)
        self.delta_c = self.per_axis(delta_c, "delta_c", positive=False)
        self.delta_w = self.per_axis(delta_w, "delta_w", positive=False)
        self.gamma_p = self.per_axis(gamma_p, "gamma_p", positive=False)
        self.gamma_i = self.per_axis(gamma_i, "gamma_i", positive=False)
        if not zeta_min > 0:
            raise ValueError("zeta_min: must be > 0")
        self.zeta_min = float(zeta_min)
        if eta0 is None:
            if eta0_gain is None:
                raise ValueError("eta0: give eta0 or eta0_gain")
            eta0 = linear_prior(rules, eta0_gain)
        eta0 = np.asarray(eta0, dtype=float)
        if eta0.shape != rules.centres.shape:
            raise ValueError(f"eta0: must have shape {rules.centres.shape}")
        self._init = np.concatenate(
            [
                eta0.ravel(),
                rules.centres.ravel(),
                rules.widths.ravel(),
                self.per_axis(kP0, "kP0", positive=False),
                self.per_axis(kI0, "kI0", positive=False),
                np.zeros(self.m),
            ]
        )
        self._cache: tuple[np.ndarray, np.ndarray] | None = None

    fuzzy_rules = property(lambda self: self.M)  # type: ignore[assignment]

    def initial_state(self) -> np.ndarray:
        return self._init.copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        labels = [f"{part}_{a}_{t}" for part in ("eta", "c", "zeta") for a in self.axes
                  for t in self.terms]
        return tuple(labels + [f"{p}_{a}" for p in ("kP", "kI", "z") for a in self.axes])

    @property
    def adaptive_parameters(self) -> int:
        return self.state.size - self.m  # z is the PI integrator, not an adapted parameter

    def _split(self):
        n, m, st = self.m * self.M, self.m, self.state
        shape = (m, self.M)
        return (st[:n].reshape(shape), st[n:2 * n].reshape(shape),
                st[2 * n:3 * n].reshape(shape), st[3 * n:3 * n + m],
                st[3 * n + m:3 * n + 2 * m], st[3 * n + 2 * m:3 * n + 3 * m])

    def force(self, sl: Sliding, model: NominalModel):
        eta, c, zeta, kP, kI, z = self._split()
        psi = normalized_basis(sl.s, c, zeta)  # eq. (60) with the adapted premise (c, zeta)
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
        d_kP = self.gamma_p * sl.s * sl.s
        d_kI = self.gamma_i * sl.s * z
        return np.concatenate([d_eta.ravel(), d_c.ravel(), d_zeta.ravel(), d_kP, d_kI, sl.s])

    def step(self, **kwargs):
        out = super().step(**kwargs)
        # projection: widths stay >= zeta_min, PI gains stay >= 0
        n, m = self.m * self.M, self.m
        self.state[2 * n:3 * n] = np.maximum(self.state[2 * n:3 * n], self.zeta_min)
        self.state[3 * n:3 * n + 2 * m] = np.maximum(self.state[3 * n:3 * n + 2 * m], 0.0)
        return out
