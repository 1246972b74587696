"""What every task-space law shares, on any arm: the nominal model, the sliding surface, the step.

A law sees only its nominal model source (``afsmc.arm.task_model``: the paper arm's closed
forms, or MuJoCo on an arm's nominal MJCF), m task axes and n joints. At each control step it
1. reads the nominal J_hat, M_x_hat, H_x_hat at the measured joint state (eq. 11-12);
2. forms the sliding surface of eq. (14)-(17): e = X - X_d, s = edot + lambda e,
   xdd_r = xdd_d - lambda edot, and F_hat = M_x_hat xdd_r + H_x_hat (eq. 20), each (m,);
3. evaluates its law ``force`` (the paper's equation) for F (N), shape (m,);
4. maps it to joint torques tau = J_hat^T F (eq. 9), N m, shape (n,), plus for n > m the
   posture term N^T (M_hat (kp (q_posture - q) - kd qd) + h_hat) (``nullspace``, logged as its
   own term), which holds the redundant joints near a posture without disturbing the task:
   N^T = I - J^T Jbar^T, and h_hat is the part of the bias (gravity) that J_hat^T H_x_hat
   leaves out, J^T Jbar^T h = (I - N^T) h;
5. integrates its adaptive state over the control period dt by one explicit Euler step,
   state_{k+1} = state_k + dt * rate(s_k, ...), after F_k was computed with state_k.

Per-axis gains are one number (every axis) or m numbers (``per_axis``); ``beta`` one number, m
numbers (diagonal) or an m x m matrix (``gain_matrix``). The adaptive state is one flat float
array ``state`` with one label per entry (``state_labels``); ``reset()`` restores its initial
value. Inputs are never kept and outputs are fresh arrays.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from afsmc.arm.params import ArmParams, Payload
from afsmc.arm.task_model import ModelSource, TaskModel, TwoLinkNominal
from afsmc.control.spec import LawSpec
from afsmc.metrics import axis_names

__all__ = [
    "AXIS_NAMES",
    "ControlOutput",
    "NominalModel",
    "Sliding",
    "TaskSpaceController",
    "as_gain_matrix",
    "as_pair",
    "gain_matrix",
    "per_axis",
]

AXIS_NAMES = ("x", "y", "z")
#: the nominal model at one state, as a law's ``force`` reads it (J, M_x, H_x, ...)
NominalModel = TaskModel


def per_axis(value: Any, m: int, name: str, *, positive: bool = True) -> np.ndarray:
    """A per-axis gain: one number for every axis or m numbers -> float array (m,), finite and
    > 0 (``positive``) or >= 0."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    if arr.shape != (m,):
        raise ValueError(f"{name}: give one number or {m} (one per task axis)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name}: must be > 0")
    if not positive and np.any(arr < 0):
        raise ValueError(f"{name}: must be >= 0")
    return arr.copy()


def gain_matrix(value: Any, m: int, name: str) -> np.ndarray:
    """beta: a number, m numbers (diagonal) or an m x m positive definite matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        arr = np.diag(per_axis(arr, m, name))
    if arr.shape != (m, m) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be a number, {m} numbers or a {m}x{m} matrix")
    if np.any(np.linalg.eigvalsh(0.5 * (arr + arr.T)) <= 0):
        raise ValueError(f"{name}: must be positive definite")
    return arr.copy()


def as_pair(value, name: str, *, positive: bool = True) -> np.ndarray:
    """A per-axis gain of the two-link arm: ``per_axis`` with m = 2."""
    return per_axis(value, 2, name, positive=positive)


def as_gain_matrix(value, name: str) -> np.ndarray:
    """beta of the two-link arm: ``gain_matrix`` with m = 2."""
    return gain_matrix(value, 2, name)


@dataclass(frozen=True, slots=True)
class Sliding:
    """Eq. (14)-(17) and (20) at one step; every field shape (m,), SI units."""

    e: np.ndarray  # X - X_d (m)
    edot: np.ndarray  # Xdot - Xdot_d (m/s)
    s: np.ndarray  # edot + lambda e (m/s)
    xdd_d: np.ndarray  # desired acceleration (m/s^2)
    xdd_r: np.ndarray  # xdd_d - lambda edot (m/s^2)
    F_hat: np.ndarray  # M_x_hat xdd_r + H_x_hat (N)


@dataclass(frozen=True, slots=True)
class ControlOutput:
    """One control step: F (N) (m,), tau = J_hat^T F (+ the posture term) (N m) (n,), s (m/s)
    (m,), and the law's terms (N, each (m,); ``nullspace`` (n,) for n > m)."""

    F: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    terms: dict[str, np.ndarray]


def model_source(nominal: ModelSource | ArmParams, payload: Payload | None) -> ModelSource:
    """A law's nominal model source; the paper arm's nominal parameters become its closed
    forms."""
    if isinstance(nominal, ArmParams):
        return TwoLinkNominal(nominal, payload)
    return nominal


class TaskSpaceController(ABC):
    """Base class of every law. Subclasses set ``name``, ``Spec``, ``term_names`` and implement
    ``force``; their gains arrive as keyword arguments of ``configure`` (or of their own
    ``__init__`` before ``super().__init__(**common)``, as a two-link law of one's own does).

    ``nominal``: the law's nominal model source (``afsmc.arm.task_model``), or the paper arm's
    nominal ``ArmParams`` (with ``nominal_payload``); lam (1/s): one number or m; dt (s): the
    control period; kp (1/s^2), kd (1/s), ``posture`` (rad, (n,); default zeros): the posture
    term for n > m.
    """

    name: ClassVar[str]
    Spec: ClassVar[type[LawSpec]] = LawSpec
    #: names of the per-axis terms returned by ``force`` (logged on /control)
    term_names: ClassVar[tuple[str, ...]] = ()
    #: number of fuzzy rules per axis (0 for a crisp law)
    fuzzy_rules: ClassVar[int] = 0

    def __init__(
        self,
        *,
        nominal: ModelSource | ArmParams,
        lam,
        dt: float,
        nominal_payload: Payload | None = None,
        posture=None,
        kp: float = 20.0,
        kd: float = 5.0,
        **gains,
    ) -> None:
        two_axis = {k: v for k, v in vars(self).items()  # a two-link law's own gains
                    if isinstance(v, np.ndarray) and v.ndim in (1, 2) and v.shape[0] == 2}
        self.nominal = model_source(nominal, nominal_payload)
        self.m, self.n = int(self.nominal.m), int(self.nominal.n)
        for key in two_axis:
            if self.m != 2:
                raise ValueError(f"{key}: 2 values (a two-axis gain) on an arm of {self.m} "
                                 "task axes")
        self.lam = per_axis(lam, self.m, "lambda")
        if not dt > 0:
            raise ValueError("dt: must be > 0")
        self.dt = float(dt)
        self.kp, self.kd = float(kp), float(kd)
        q0 = np.zeros(self.n) if posture is None else np.asarray(posture, dtype=float)
        if q0.shape != (self.n,):
            raise ValueError(f"nullspace.posture: give {self.n} joint angles")
        self.posture = q0.copy()
        self.rcond = float(getattr(self.nominal, "rcond", 0.0))
        self.configure(**gains)
        self._initial_state = self.initial_state()
        self.state = self._initial_state.copy()

    def configure(self, **gains) -> None:
        """Take the law's gains (each validated against m); the base law has none."""
        if gains:
            raise TypeError(f"{type(self).__name__}: unexpected parameters {sorted(gains)}")

    @classmethod
    def from_spec(
        cls,
        spec: LawSpec,
        *,
        nominal: ModelSource | ArmParams,
        dt: float,
        nominal_payload: Payload | None = None,
        posture=None,
    ) -> TaskSpaceController:
        """The law with the gains of a validated ``Spec``: each field but the shared ones
        (``type``, ``lambda``, ``feedback``, ``nullspace``, ``regularisation``) is passed by
        name. ``posture``: the joint angles the posture term holds when the Spec gives none.
        Raises ``ValueError`` naming the field when a value is refused."""
        gains = spec.model_dump(exclude={"type", "lam", "feedback", "nullspace",
                                         "regularisation"})
        ns = getattr(spec, "nullspace", None)
        extra: dict[str, Any] = {}
        if ns is not None and (ns.posture is not None or posture is not None):
            extra["posture"] = ns.posture if ns.posture is not None else posture
        if ns is not None:
            extra.update(kp=ns.kp, kd=ns.kd)
        return cls(nominal=nominal, lam=spec.lam, dt=dt, nominal_payload=nominal_payload,
                   **extra, **gains)

    # ---------------------------------------------------------- shapes
    @property
    def axes(self) -> tuple[str, ...]:
        """The task axes' names: x, y on a planar arm (the paper's), x, y, z in space,
        x, y, z, rx, ry, rz on a pose task (the orientation error's components) and x, y, z,
        ru, rv on a pointed axis (``afsmc.metrics.axis_names``)."""
        return axis_names(self.m)

    def per_axis(self, value: Any, name: str, *, positive: bool = True) -> np.ndarray:
        return per_axis(value, self.m, name, positive=positive)

    def gain_matrix(self, value: Any, name: str) -> np.ndarray:
        return gain_matrix(value, self.m, name)

    # ---------------------------------------------------------- adaptive state
    def initial_state(self) -> np.ndarray:
        """Initial adaptive state (flat array); empty for a law without one."""
        return np.zeros(0)

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ()

    @property
    def adaptive_parameters(self) -> int:
        """How many parameters the law adapts online (the paper's cost measure)."""
        return self.state.size

    def rate(self, sliding: Sliding) -> np.ndarray:
        """d(state)/dt at this step (same shape as ``state``)."""
        return np.zeros(0)

    def reset(self) -> None:
        """Restore the initial adaptive state."""
        self.state = self._initial_state.copy()

    @property
    def nominal_payload(self) -> Any:
        """The payload the law's model knows of (the paper's arm; None elsewhere)."""
        return getattr(self.nominal, "payload", None)

    def set_nominal_payload(self, payload: Any) -> None:
        """Tell the controller's model about a grasp/release (only if a scenario asks)."""
        self.nominal.set_payload(payload)

    # ---------------------------------------------------------- the step
    def model(self, q: np.ndarray, qd: np.ndarray) -> TaskModel:
        """J_hat, M_x_hat, H_x_hat (and the null-space terms) at the measured joint state."""
        return self.nominal.at(q, qd)

    def sliding(self, model: TaskModel, x, xd, x_des, xd_des, xdd_des) -> Sliding:
        """Eq. (14)-(17), (20)."""
        e = np.asarray(x, dtype=float) - x_des
        edot = np.asarray(xd, dtype=float) - xd_des
        s = edot + self.lam * e
        xdd_d = np.array(xdd_des, dtype=float)
        xdd_r = xdd_d - self.lam * edot
        F_hat = model.M_x @ xdd_r + model.H_x
        return Sliding(e, edot, s, xdd_d, xdd_r, F_hat)

    @abstractmethod
    def force(self, sl: Sliding, model: TaskModel) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The control law: (F (m,) in N, {term name: (m,) array})."""

    def nullspace(self, model: TaskModel, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """N^T (M_hat (kp (posture - q) - kd qd) + h_hat) (N m), (n,); for n > m only."""
        assert model.N_T is not None and model.M is not None and model.h is not None
        return model.N_T @ (model.M @ (self.kp * (self.posture - q) - self.kd * qd) + model.h)

    def step(self, *, q, qd, x, xd, x_des, xd_des, xdd_des,
             model: TaskModel | None = None) -> ControlOutput:
        """One control step from the measured joint state q (rad), qd (rad/s) (n,), the
        measured task-space state x (m), xd (m/s) and the reference x_des, xd_des, xdd_des,
        each (m,). ``model``: the nominal model at (q, qd) when the caller has formed it."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        if model is None:
            model = self.model(q, qd)
        sl = self.sliding(model, x, xd, x_des, xd_des, xdd_des)
        F, terms = self.force(sl, model)
        tau = model.J.T @ F
        if self.n > self.m:
            null = self.nullspace(model, q, qd)
            tau = tau + null
            terms = {**terms, "nullspace": null}
        if self.state.size:
            self.state = self.state + self.dt * self.rate(sl)
        return ControlOutput(F, tau, sl.s, terms)
