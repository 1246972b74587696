"""Sliding mode control in task space: eq. (19), eq. (36), and a boundary-layer variant."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from afsmc.control.base import NominalModel, Sliding, TaskSpaceController
from afsmc.control.spec import Gain, GainMatrix, LawSpec, param

__all__ = ["SMC19", "SMC36", "SMCBoundary"]


class SMC19Spec(LawSpec):
    K: Gain = param(150.0, "N", "switching gain (Table 2 on the paper's arm)",
                    tune=(1.0, 2000.0), log=True, paper=[170.0, 150.0])


class SMC36Spec(SMC19Spec):
    beta: GainMatrix = param(80.0, "N s/m", "damping gain, positive definite (Table 2)",
                             tune=(1.0, 1000.0), log=True, paper=[[80.0, 0.0], [0.0, 80.0]])


class SMCBoundarySpec(SMC36Spec):
    phi: Gain = param(0.05, "m/s", "boundary-layer half width", tune=(1e-3, 1.0), log=True,
                      paper=[0.05, 0.05])


class SMC19(TaskSpaceController):
    """Eq. (19)-(20): F = F_hat - K sgn(s).

    K (N), shape (m,): switching gain, eq. (44) asks K_i > |Delta f_i|.
    """

    name = "smc19"
    Spec = SMC19Spec
    term_names: ClassVar[tuple[str, ...]] = ("switching",)

    def configure(self, *, K) -> None:  # type: ignore[override]
        self.K = self.per_axis(K, "K")

    def force(self, sl: Sliding, model: NominalModel):
        switching = self.K * np.sign(sl.s)
        return sl.F_hat - switching, {"switching": switching}


class SMC36(TaskSpaceController):
    """Eq. (36): F = F_hat - K sgn(s) - beta s.

    K (N), shape (m,); beta (N s/m), shape (m, m), positive definite, eq. (45).
    """

    name = "smc36"
    Spec = SMC36Spec
    term_names: ClassVar[tuple[str, ...]] = ("switching", "damping")

    def configure(self, *, K, beta) -> None:  # type: ignore[override]
        self.K = self.per_axis(K, "K")
        self.beta = self.gain_matrix(beta, "beta")

    def switching(self, s: np.ndarray) -> np.ndarray:
        """K sgn(s) (N), (m,)."""
        return self.K * np.sign(s)

    def force(self, sl: Sliding, model: NominalModel):
        switching = self.switching(sl.s)
        damping = self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}


class SMCBoundary(SMC36):
    """Baseline: eq. (36) with a boundary layer, F = F_hat - K sat(s / phi) - beta s.

    phi (m/s), shape (m,): boundary-layer half width; inside it the switching is linear.
    """

    name = "smc_boundary"
    Spec = SMCBoundarySpec

    def configure(self, *, K, beta, phi) -> None:  # type: ignore[override]
        super().configure(K=K, beta=beta)
        self.phi = self.per_axis(phi, "phi")

    def switching(self, s: np.ndarray) -> np.ndarray:
        """K sat(s / phi) (N), (m,)."""
        return self.K * np.clip(s / self.phi, -1.0, 1.0)
