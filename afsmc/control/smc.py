"""Sliding mode control in task space: eq. (19), eq. (36), and a boundary-layer variant."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController, as_gain_matrix, as_pair
from afsmc.control.spec import LawSpec, Matrix2, PosPair, param

__all__ = ["SMC19", "SMC36", "SMCBoundary"]


class SMC19Spec(LawSpec):
    K: PosPair = param([170.0, 150.0], "N", "switching gain (Table 2)", tune=(1.0, 2000.0),
                       log=True)


class SMC36Spec(SMC19Spec):
    beta: Matrix2 = param([[80.0, 0.0], [0.0, 80.0]], "N s/m", "damping gain, positive "
                          "definite (Table 2)", tune=(1.0, 1000.0), log=True)


class SMCBoundarySpec(SMC36Spec):
    phi: PosPair = param([0.05, 0.05], "m/s", "boundary-layer half width", tune=(1e-3, 1.0),
                         log=True)


class SMC19(TaskSpaceController):
    """Eq. (19)-(20): F = F_hat - K sgn(s).

    K (N), shape (2,): switching gain, eq. (44) asks K_i > |Delta f_i|.
    """

    name = "smc19"
    Spec = SMC19Spec
    term_names: ClassVar[tuple[str, ...]] = ("switching",)

    def __init__(self, *, K, **common) -> None:
        self.K = as_pair(K, "K")
        super().__init__(**common)

    def force(self, sl: Sliding, model: NominalModel):
        switching = self.K * np.sign(sl.s)
        return sl.F_hat - switching, {"switching": switching}


class SMC36(TaskSpaceController):
    """Eq. (36): F = F_hat - K sgn(s) - beta s.

    K (N), shape (2,); beta (N s/m), shape (2, 2), positive definite, eq. (45).
    """

    name = "smc36"
    Spec = SMC36Spec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def __init__(self, *, K, beta, **common) -> None:
        self.K = as_pair(K, "K")
        self.beta = as_gain_matrix(beta, "beta")
        super().__init__(**common)

    def force(self, sl: Sliding, model: NominalModel):
        switching = self.K * np.sign(sl.s)
        damping = self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}


class SMCBoundary(TaskSpaceController):
    """Baseline: eq. (36) with a boundary layer, F = F_hat - K sat(s / phi) - beta s.

    phi (m/s), shape (2,): boundary-layer half width; inside it the switching is linear.
    """

    name = "smc_boundary"
    Spec = SMCBoundarySpec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def __init__(self, *, K, beta, phi, **common) -> None:
        self.K = as_pair(K, "K")
        self.beta = as_gain_matrix(beta, "beta")
        self.phi = as_pair(phi, "phi")
        super().__init__(**common)

    def force(self, sl: Sliding, model: NominalModel):
        switching = self.K * np.clip(sl.s / self.phi, -1.0, 1.0)
        damping = self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}
