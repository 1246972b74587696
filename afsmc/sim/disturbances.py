"""Task-space disturbances T_dX(t) (N) of eq. (12)-(13), and seeded sensor noise.

In M_x Xdd + V_x + G_x + T_dX = F the disturbance enters on the model side, so the plant
receives the external tip force F_ext = -T_dX (docs/paper.md). Each term is evaluated on the whole
time grid before the run (``T_dX(ts, rng)``, shape (N, m), one column per task axis), so a run
is deterministic given its seed and the loop does no random draws.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Constant",
    "Disturbance",
    "SensorNoise",
    "Sine",
    "Step",
    "WhiteNoise",
    "total_disturbance",
]


class Disturbance(ABC):
    @abstractmethod
    def T_dX(self, ts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """T_dX at times ``ts`` (N,), shape (N, m), in N."""


@dataclass(frozen=True)
class Sine(Disturbance):
    """T_dX = amplitude sin(omega t + phase); the paper's is 5 sin(t) on both axes."""

    amplitude: tuple[float, ...] = (5.0, 5.0)
    omega: float = 1.0
    phase: float = 0.0

    def T_dX(self, ts, rng):
        return np.sin(self.omega * ts + self.phase)[:, None] * np.asarray(self.amplitude)


@dataclass(frozen=True)
class Step(Disturbance):
    """T_dX = value for t >= t0, 0 before."""

    value: tuple[float, ...]
    t0: float

    def T_dX(self, ts, rng):
        return (ts >= self.t0)[:, None] * np.asarray(self.value, dtype=float)


@dataclass(frozen=True)
class Constant(Disturbance):
    value: tuple[float, ...]

    def T_dX(self, ts, rng):
        return np.tile(np.asarray(self.value, dtype=float), (len(ts), 1))


@dataclass(frozen=True)
class WhiteNoise(Disturbance):
    """Gaussian noise of standard deviation ``sigma`` (N) per axis, drawn once per control step."""

    sigma: tuple[float, ...]

    def T_dX(self, ts, rng):
        sigma = np.asarray(self.sigma, dtype=float)
        return rng.normal(0.0, 1.0, (len(ts), len(sigma))) * sigma


def total_disturbance(
    terms: list[Disturbance], ts: np.ndarray, rng: np.random.Generator, m: int = 2
) -> np.ndarray:
    """Sum of the terms' T_dX on the grid ``ts``, shape (N, m)."""
    out = np.zeros((len(ts), m))
    for term in terms:
        out += term.T_dX(ts, rng)
    return out


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of additive Gaussian measurement noise (0 = none).

    tip_position (m), tip_velocity (m/s), joint_position (rad), joint_velocity (rad/s).
    """

    tip_position: float = 0.0
    tip_velocity: float = 0.0
    joint_position: float = 0.0
    joint_velocity: float = 0.0

    @property
    def active(self) -> bool:
        return any(
            v > 0
            for v in (
                self.tip_position,
                self.tip_velocity,
                self.joint_position,
                self.joint_velocity,
            )
        )

    def draw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Noise for n steps, shape (n, 4, 2): [x, xd, q, qd] per step."""
        sig = np.array(
            [self.tip_position, self.tip_velocity, self.joint_position, self.joint_velocity]
        )
        return rng.normal(0.0, 1.0, (n, 4, 2)) * sig[None, :, None]
