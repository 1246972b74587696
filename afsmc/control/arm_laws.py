"""The task-space laws on any arm: task space of dimension m, n joints, null-space posture.

A law here sees the nominal model of an arm at the measured state (``afsmc.arm.task_model``:
J_hat, M_x_hat, H_x_hat from MuJoCo on the nominal MJCF) and the measured tool point. It forms
the paper's sliding surface per axis (eq. 14-17, 20), its force F (m,) and

    tau = J_hat^T F + N^T (M_hat (kp (q_posture - q) - kd qd) + h_hat),   N^T = I - J^T Jbar^T,

the second term (``nullspace``, logged as its own term) holding the joints near a posture
(default: the initial one) without disturbing the task for n > m (zero for n = m). Its h_hat is
the part of the bias (gravity) that J_hat^T H_x_hat leaves out, J^T Jbar^T h = (I - N^T) h:
without it gravity drives the redundant joints. Per-axis
gains are a number (every axis) or m numbers; ``beta`` a number, m numbers (diagonal) or an
m x m matrix; one fuzzy rule base per axis. The Spec of each law declares them once.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from afsmc.control.base import ControlOutput, Sliding
from afsmc.control.fuzzy import RuleBase, term_names
from afsmc.control.spec import Finite, NonNeg, Pos, RulesSpec, Strict, param

if TYPE_CHECKING:  # MuJoCo's model: a law only reads its numbers
    from afsmc.arm.task_model import TaskModel

__all__ = ["AFSMC80Arm", "AFSMC80ArmSpec", "ArmLaw", "ArmLawSpec", "ComputedTorqueArm", "Gain",
           "GainMatrix", "NonNegGain", "gain_matrix", "initial_consequents", "per_axis"]

AXIS_NAMES = ("x", "y", "z")
#: a per-axis gain: one number (every axis) or m numbers (``per_axis``)
Gain = Pos | list[Pos]
NonNegGain = NonNeg | list[NonNeg]
#: a gain matrix: one number, m numbers (its diagonal) or m x m numbers (``gain_matrix``)
GainMatrix = Pos | list[Pos] | list[list[Finite]]


def per_axis(value: Any, m: int, name: str) -> np.ndarray:
    """A per-axis gain: one number for every axis or m numbers -> float array (m,)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    if arr.shape != (m,):
        raise ValueError(f"{name}: give one number or {m} (one per task axis)")
    return arr.copy()


def gain_matrix(value: Any, m: int, name: str) -> np.ndarray:
    """beta: a number, m numbers (diagonal) or an m x m positive definite matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        arr = np.diag(per_axis(arr, m, name))
    if arr.shape != (m, m):
        raise ValueError(f"{name}: must be a number, {m} numbers or a {m}x{m} matrix")
    if np.any(np.linalg.eigvalsh(0.5 * (arr + arr.T)) <= 0):
        raise ValueError(f"{name}: must be positive definite")
    return arr


def initial_consequents(gain: Any, centres: np.ndarray, m: int) -> np.ndarray:
    """eta_j(0) = gain c_j / max |c| per axis (``eta0_gain``: one number or m), shape
    centres' (m, M): the fuzzy laws start from a linear map of s."""
    g = per_axis(gain, m, "eta0_gain")
    return g[:, None] * centres / np.abs(centres).max(axis=1, keepdims=True)


class NullspaceSpec(Strict):
    """The posture term for n > m: kp (1/s^2), kd (1/s); ``posture`` (rad, n) or None (the
    initial joint angles)."""

    kp: NonNeg = 20.0
    kd: NonNeg = 5.0
    posture: list[Finite] | None = None


class RegularisationSpec(Strict):
    """(J M^-1 J^T)^-1 drops singular values below ``rcond`` x the largest (mjctrl: 1e-2)."""

    rcond: Annotated[float, Field(gt=0, lt=1)] = 1e-2


class ArmLawSpec(Strict):
    """What every arm law's section shares: ``type``, lambda (1/s), the null-space posture term
    and the regularisation of M_x."""

    type: str
    lam: Gain = param(30.0, "1/s", "sliding surface slope, s = edot + lambda e",
                      tune=(5.0, 200.0), log=True, alias="lambda")
    nullspace: NullspaceSpec = param(NullspaceSpec(), "", "posture term (n > m): kp, kd, posture")
    regularisation: RegularisationSpec = param(RegularisationSpec(), "",
                                               "pseudo-inverse threshold of M_x")


class ArmLaw(ABC):
    """Base class of the arm laws: the surface, the force, the torque with the posture term."""

    name: ClassVar[str]
    Spec: ClassVar[type[ArmLawSpec]] = ArmLawSpec
    term_names: ClassVar[tuple[str, ...]] = ()

    def __init__(self, spec: ArmLawSpec, *, m: int, n: int, dt: float,
                 posture: np.ndarray) -> None:
        self.m, self.n, self.dt = int(m), int(n), float(dt)
        self.lam = per_axis(spec.lam, self.m, "lambda")
        ns = spec.nullspace
        self.kp, self.kd = float(ns.kp), float(ns.kd)
        q0 = np.asarray(ns.posture if ns.posture is not None else posture, dtype=float)
        if q0.shape != (self.n,):
            raise ValueError(f"nullspace.posture: give {self.n} joint angles")
        self.posture = q0
        self.rcond = spec.regularisation.rcond
        self._initial_state = self.initial_state()
        self.state = self._initial_state.copy()

    @property
    def axes(self) -> tuple[str, ...]:
        return AXIS_NAMES[: self.m] if self.m == 3 else ("x", "y")

    def initial_state(self) -> np.ndarray:
        return np.zeros(0)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ()

    def rate(self, sl: Sliding) -> np.ndarray:
        return np.zeros(0)

    def reset(self) -> None:
        self.state = self._initial_state.copy()

    def sliding(self, tm: TaskModel, x, xd, x_des, xd_des, xdd_des) -> Sliding:
        e = np.asarray(x, dtype=float) - x_des
        edot = np.asarray(xd, dtype=float) - xd_des
        xdd_d = np.array(xdd_des, dtype=float)
        xdd_r = xdd_d - self.lam * edot
        return Sliding(e, edot, edot + self.lam * e, xdd_d, xdd_r, tm.M_x @ xdd_r + tm.H_x)

    @abstractmethod
    def force(self, sl: Sliding, tm: TaskModel) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The law: F (m,) in N and its named terms (each (m,))."""

    def nullspace(self, tm: TaskModel, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """N^T (M_hat (kp (posture - q) - kd qd) + h_hat) (N m), (n,); zero for n = m."""
        if self.n == self.m:
            return np.zeros(self.n)
        return tm.N_T @ (tm.M @ (self.kp * (self.posture - q) - self.kd * qd) + tm.h)

    def step(self, tm: TaskModel, *, q, qd, x, xd, x_des, xd_des, xdd_des) -> ControlOutput:
        """One control step on the nominal model ``tm`` at the measured state."""
        sl = self.sliding(tm, x, xd, x_des, xd_des, xdd_des)
        F, terms = self.force(sl, tm)
        null = self.nullspace(tm, np.asarray(q, dtype=float), np.asarray(qd, dtype=float))
        tau = tm.J.T @ F + null
        if self.state.size:
            self.state = self.state + self.dt * self.rate(sl)
        return ControlOutput(F, tau, sl.s, {**terms, "nullspace": null})


class ComputedTorqueArmSpec(ArmLawSpec):
    Kp: Gain = param(400.0, "1/s^2", "position gain (w^2, w = 20 rad/s)", tune=(10.0, 1e5),
                     log=True)
    Kd: Gain = param(40.0, "1/s", "velocity gain (2 w)", tune=(1.0, 1000.0), log=True)


class ComputedTorqueArm(ArmLaw):
    """F = M_x_hat (xdd_d - Kd edot - Kp e) + H_x_hat: no robust term."""

    name = "computed_torque"
    Spec = ComputedTorqueArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("pd",)

    def __init__(self, spec: ComputedTorqueArmSpec, **common) -> None:  # type: ignore[override]
        super().__init__(spec, **common)
        self.Kp = per_axis(spec.Kp, self.m, "Kp")
        self.Kd = per_axis(spec.Kd, self.m, "Kd")

    def force(self, sl, tm):
        pd = -self.Kd * sl.edot - self.Kp * sl.e
        return tm.M_x @ (sl.xdd_d + pd) + tm.H_x, {"pd": pd}


class AFSMC80ArmSpec(ArmLawSpec):
    beta: GainMatrix = param(80.0, "N s/m", "damping gain", tune=(1.0, 1000.0), log=True)
    rules: RulesSpec = param(RulesSpec(count=5, half_range=0.2), "m/s",
                             "Gaussian rule base on s, one per axis: count, half_range")
    delta: NonNegGain = param(2000.0, "N/m", "consequent adaptation rate, eq. (77)",
                              tune=(10.0, 1e5), log=True)
    eta0_gain: NonNegGain = param(150.0, "N", "initial consequents eta_j = gain c_j / max|c|",
                                  tune=(1.0, 2000.0), log=True)
    Gamma: NonNegGain = param(2.0, "N", "robust gain of eq. (80)", tune=(0.1, 100.0), log=True)
    gamma_mode: Literal["sign", "tanh"] = param("sign", "", "Gamma sgn(s) or Gamma tanh(s/w)")
    gamma_width: Pos = param(0.01, "m/s", "width of tanh for gamma_mode tanh",
                             tune=(1e-3, 0.5), log=True)


class AFSMC80Arm(ArmLaw):
    """Eq. (80) per task axis: F = F_hat - Gamma sgn(s) - rho - beta s, rho_i = eta_i^T Psi(s_i),
    d eta_i/dt = delta_i s_i Psi(s_i). Adaptive state: eta (m M,)."""

    name = "afsmc80"
    Spec = AFSMC80ArmSpec
    term_names: ClassVar[tuple[str, ...]] = ("rho", "robust", "damping")

    def __init__(self, spec: AFSMC80ArmSpec, *, m: int, **common) -> None:  # type: ignore[override]
        r = spec.rules
        if r.centres is None:
            self.rules = RuleBase.uniform(m, term_names(r.count), r.half_range)
        else:
            widths = r.widths or [float(np.min(np.diff(sorted(r.centres))))]
            base = RuleBase.of(r.centres, widths)
            self.rules = RuleBase(np.tile(base.centres[:1], (m, 1)),
                                  np.tile(base.widths[:1], (m, 1)), base.terms)
        self._eta0 = initial_consequents(spec.eta0_gain, self.rules.centres, m)
        self.beta = gain_matrix(spec.beta, m, "beta")
        self.delta = per_axis(spec.delta, m, "delta")
        self.Gamma = per_axis(spec.Gamma, m, "Gamma")
        self.gamma_mode, self.gamma_width = spec.gamma_mode, float(spec.gamma_width)
        self._psi = np.zeros_like(self._eta0)
        super().__init__(spec, m=m, **common)

    def initial_state(self) -> np.ndarray:
        return self._eta0.ravel().copy()

    @property
    def state_labels(self) -> tuple[str, ...]:
        return tuple(f"eta_{a}_{t}" for a in self.axes for t in self.rules.terms)

    def force(self, sl, tm):
        self._psi = self.rules.basis(sl.s)
        rho = (self.state.reshape(self._eta0.shape) * self._psi).sum(axis=1)
        robust = (self.Gamma * np.sign(sl.s) if self.gamma_mode == "sign"
                  else self.Gamma * np.tanh(sl.s / self.gamma_width))
        damping = self.beta @ sl.s
        return sl.F_hat - robust - rho - damping, {"rho": rho, "robust": robust,
                                                    "damping": damping}

    def rate(self, sl: Sliding) -> np.ndarray:
        return (self.delta[:, None] * sl.s[:, None] * self._psi).ravel()
