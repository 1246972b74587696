"""What every task-space controller shares: the nominal model, the sliding surface, the step.

A controller sees only the nominal (mis-estimated) parameters. At each control step it
1. forms the nominal Jacobian J_hat(q), M_x_hat(q), H_x_hat(q, qd) (eq. 11-12, no disturbance);
2. forms the sliding surface of eq. (14)-(17): e = X - X_d, s = edot + lambda e,
   xdd_r = xdd_d - lambda edot, and F_hat = M_x_hat xdd_r + H_x_hat (eq. 20);
3. evaluates its law ``force`` (the paper's equation) for F (N), shape (2,);
4. maps it to joint torques tau = J_hat^T F (eq. 9), N m, shape (2,);
5. integrates its adaptive state over the control period dt by one explicit Euler step,
   state_{k+1} = state_k + dt * rate(s_k, ...), after F_k was computed with state_k.

The adaptive state is one flat float array ``state`` with one label per entry
(``state_labels``); ``reset()`` restores its initial value. Inputs are never kept and outputs
are fresh arrays, so a controller never aliases the caller's arrays.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from afsmc.arm import dynamics as dyn
from afsmc.arm.params import ArmParams, Payload
from afsmc.control.spec import LawSpec

__all__ = [
    "ControlOutput",
    "NominalModel",
    "Sliding",
    "TaskSpaceController",
    "as_gain_matrix",
    "as_pair",
]


def as_pair(value, name: str, *, positive: bool = True) -> np.ndarray:
    """A per-axis gain: a number or two numbers -> float array (2,), validated."""
    arr = np.broadcast_to(np.asarray(value, dtype=float), (2,)).copy()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name}: must be > 0")
    if not positive and np.any(arr < 0):
        raise ValueError(f"{name}: must be >= 0")
    return arr


def as_gain_matrix(value, name: str) -> np.ndarray:
    """beta of eq. (36): a number, two numbers (diagonal) or a 2x2 positive definite matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        arr = np.diag(np.broadcast_to(arr, (2,)))
    if arr.shape != (2, 2) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be a number, two numbers or a 2x2 matrix")
    if np.any(np.linalg.eigvalsh(0.5 * (arr + arr.T)) <= 0):
        raise ValueError(f"{name}: must be positive definite")
    return arr.copy()


@dataclass(frozen=True, slots=True)
class NominalModel:
    """The controller's model at the measured state: J_hat (m/rad), M_x_hat (kg), H_x_hat (N)."""

    J: np.ndarray
    M_x: np.ndarray
    H_x: np.ndarray


@dataclass(frozen=True, slots=True)
class Sliding:
    """Eq. (14)-(17) and (20) at one step; every field shape (2,), SI units."""

    e: np.ndarray  # X - X_d (m)
    edot: np.ndarray  # Xdot - Xdot_d (m/s)
    s: np.ndarray  # edot + lambda e (m/s)
    xdd_d: np.ndarray  # desired acceleration (m/s^2)
    xdd_r: np.ndarray  # xdd_d - lambda edot (m/s^2)
    F_hat: np.ndarray  # M_x_hat xdd_r + H_x_hat (N)


@dataclass(frozen=True, slots=True)
class ControlOutput:
    """One control step: F (N), tau = J_hat^T F (N m), s (m/s), and the law's terms (N)."""

    F: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    terms: dict[str, np.ndarray]


class TaskSpaceController(ABC):
    """Base class. Subclasses set ``name``, ``Spec``, ``term_names`` and implement ``force``.

    ``Spec`` (a ``afsmc.control.spec.LawSpec``) declares the law's parameters with units,
    defaults and ranges; ``from_spec`` builds the law from a validated one. A law of one's own
    is a subclass like any built-in one, named in a scenario as ``type: package.module:Class``.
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
        nominal: ArmParams,
        lam,
        dt: float,
        nominal_payload: Payload | None = None,
    ) -> None:
        self.nominal = nominal
        self.nominal_payload = nominal_payload
        self.lam = as_pair(lam, "lambda")
        if not dt > 0:
            raise ValueError("dt: must be > 0")
        self.dt = float(dt)
        self._initial_state = self.initial_state()
        self.state = self._initial_state.copy()

    @classmethod
    def from_spec(
        cls,
        spec: LawSpec,
        *,
        nominal: ArmParams,
        dt: float,
        nominal_payload: Payload | None = None,
    ) -> TaskSpaceController:
        """The law with the gains of a validated ``Spec``: each field but ``type``, ``lambda``
        and ``feedback`` is passed to ``__init__`` by name. Raises ``ValueError`` naming the
        field when a value is refused."""
        gains = spec.model_dump(exclude={"type", "lam", "feedback"})
        return cls(nominal=nominal, lam=spec.lam, dt=dt, nominal_payload=nominal_payload,
                   **gains)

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

    def set_nominal_payload(self, payload: Payload | None) -> None:
        """Tell the controller's model about a grasp/release (only if a scenario asks)."""
        self.nominal_payload = payload

    # ---------------------------------------------------------- the step
    def model(self, q: np.ndarray, qd: np.ndarray) -> NominalModel:
        """J_hat, M_x_hat, H_x_hat at the measured joint state (eq. 11-12, nominal params)."""
        J, M_x, H_x = dyn.task_space_model(q, qd, self.nominal, self.nominal_payload)
        return NominalModel(J, M_x, H_x)

    def sliding(self, model: NominalModel, x, xd, x_des, xd_des, xdd_des) -> Sliding:
        """Eq. (14)-(17), (20)."""
        e = np.asarray(x, dtype=float) - x_des
        edot = np.asarray(xd, dtype=float) - xd_des
        s = edot + self.lam * e
        xdd_d = np.array(xdd_des, dtype=float)
        xdd_r = xdd_d - self.lam * edot
        F_hat = model.M_x @ xdd_r + model.H_x
        return Sliding(e, edot, s, xdd_d, xdd_r, F_hat)

    @abstractmethod
    def force(self, sl: Sliding, model: NominalModel) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The control law: (F (2,) in N, {term name: (2,) array})."""

    def step(self, *, q, qd, x, xd, x_des, xd_des, xdd_des) -> ControlOutput:
        """One control step from the measured joint state q (rad), qd (rad/s), the measured
        task-space state x (m), xd (m/s) and the reference x_des, xd_des, xdd_des, each (2,)."""
        model = self.model(np.asarray(q, dtype=float), np.asarray(qd, dtype=float))
        sl = self.sliding(model, x, xd, x_des, xd_des, xdd_des)
        F, terms = self.force(sl, model)
        tau = model.J.T @ F
        if self.state.size:
            self.state = self.state + self.dt * self.rate(sl)
        return ControlOutput(F, tau, sl.s, terms)
