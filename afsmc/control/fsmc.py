"""Fuzzy sliding mode control, eq. (47)-(54)."""

from __future__ import annotations

from typing import ClassVar

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController
from afsmc.control.fuzzy import smf, zmf
from afsmc.control.smc import SMC36Spec
from afsmc.control.spec import Pos, param

__all__ = ["FSMC"]


class FSMCSpec(SMC36Spec):
    half_width: Pos = param(0.5, "m/s", "half width of the Z/S membership functions, "
                            "eq. (49)-(50)", tune=(0.01, 2.0), log=True)


class FSMC(TaskSpaceController):
    """Eq. (47)-(54), per axis: a two-rule first-order TSK system on (s, F_p, F_n).

    F_p = F_hat + K - beta s (the law for s < 0), F_n = F_hat - K - beta s (s > 0), eq. (47).
    Rule 1: if s is A_1^1 (Z-shaped, eq. 49) then y = F_p; rule 2: if s is A_1^2 (S-shaped,
    eq. 50) then y = F_n (eq. 48 with a_2^1 = a_3^2 = 1, the rest 0). A_2 = A_3 = 1 inside the
    force bounds (eq. 51-52), the product t-norm (54) and the weighted mean (53) give

        F = (f1 F_p + f2 F_n) / (f1 + f2) = zmf(s) F_p + smf(s) F_n,

    a smooth saturation of the switching term. K (N) shape (m,); beta (N s/m) (m, m);
    ``half_width`` (m/s) of the Z/S functions, 0.5 in eq. (49)-(50).
    """

    name = "fsmc"
    Spec = FSMCSpec
    term_names: ClassVar[tuple[str, ...]] = ("F_p", "F_n", "w_p")
    fuzzy_rules = 2

    def configure(self, *, K, beta, half_width: float = 0.5) -> None:  # type: ignore[override]
        self.K = self.per_axis(K, "K")
        self.beta = self.gain_matrix(beta, "beta")
        if not half_width > 0:
            raise ValueError("half_width: must be > 0")
        self.half_width = float(half_width)

    def force(self, sl: Sliding, model: NominalModel):
        damping = self.beta @ sl.s
        F_p = sl.F_hat + self.K - damping  # eq. (47), s < 0
        F_n = sl.F_hat - self.K - damping  # eq. (47), s > 0
        f1 = zmf(sl.s, self.half_width)  # eq. (49), (54): A_2 = A_3 = 1
        f2 = smf(sl.s, self.half_width)  # eq. (50)
        F = (f1 * F_p + f2 * F_n) / (f1 + f2)  # eq. (53)
        return F, {"F_p": F_p, "F_n": F_n, "w_p": f1 / (f1 + f2)}
