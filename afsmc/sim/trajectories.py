"""Desired task-space paths X_d(t) with analytic first and second derivatives.

Every trajectory maps time t (s) to (x_d, xd_d, xdd_d), each of shape (2,), in m, m/s, m/s^2.
``sample(ts)`` evaluates a whole time grid at once, shape (N, 2) each. ``check_path`` refuses,
before a run, a path that leaves the workspace or comes within a margin of the elbow
singularity.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from afsmc.arm.kinematics import elbow_cosine, measured_point
from afsmc.arm.params import ArmParams, Payload

__all__ = [
    "Circle",
    "FigureEight",
    "MinimumJerk",
    "PathError",
    "Trajectory",
    "check_path",
]


class PathError(ValueError):
    """The desired path is unreachable or passes too close to the elbow singularity."""


class Trajectory(ABC):
    """A desired tip path."""

    @abstractmethod
    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, xd_d, xdd_d) at the times ``t`` (N,), each of shape (N, 2)."""

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_d, xd_d, xdd_d) at one time, each of shape (2,)."""
        x, xd, xdd = self.sample(np.array([t], dtype=float))
        return x[0], xd[0], xdd[0]


@dataclass(frozen=True)
class Circle(Trajectory):
    """x_d = centre + radius (cos(w t + phase), sin(w t + phase)); w = 2 pi / period."""

    centre: tuple[float, float]
    radius: float
    period: float
    phase: float = 0.0

    def sample(self, t):
        w = 2.0 * math.pi / self.period
        a = w * np.asarray(t, dtype=float) + self.phase
        c, s = np.cos(a), np.sin(a)
        r = self.radius
        x = np.stack([self.centre[0] + r * c, self.centre[1] + r * s], axis=1)
        xd = np.stack([-r * w * s, r * w * c], axis=1)
        xdd = np.stack([-r * w * w * c, -r * w * w * s], axis=1)
        return x, xd, xdd


@dataclass(frozen=True)
class FigureEight(Trajectory):
    """Lissajous 1:2: x = cx + ax sin(w t), y = cy + ay sin(2 w t); w = 2 pi / period."""

    centre: tuple[float, float]
    amplitude: tuple[float, float]
    period: float

    def sample(self, t):
        w = 2.0 * math.pi / self.period
        t = np.asarray(t, dtype=float)
        ax, ay = self.amplitude
        s1, c1 = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        x = np.stack([self.centre[0] + ax * s1, self.centre[1] + ay * s2], axis=1)
        xd = np.stack([ax * w * c1, 2 * ay * w * c2], axis=1)
        xdd = np.stack([-ax * w * w * s1, -4 * ay * w * w * s2], axis=1)
        return x, xd, xdd


@dataclass(frozen=True)
class MinimumJerk(Trajectory):
    """Minimum-jerk move from ``start`` to ``goal`` over [t0, t0 + duration], at rest outside."""

    start: tuple[float, float]
    goal: tuple[float, float]
    duration: float
    t0: float = 0.0

    def sample(self, t):
        tau = np.clip((np.asarray(t, dtype=float) - self.t0) / self.duration, 0.0, 1.0)
        inside = (np.asarray(t) > self.t0) & (np.asarray(t) < self.t0 + self.duration)
        p = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        dp = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.duration * inside
        ddp = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.duration**2 * inside
        d = np.asarray(self.goal, dtype=float) - np.asarray(self.start, dtype=float)
        x = np.asarray(self.start, dtype=float) + p[:, None] * d
        return x, dp[:, None] * d, ddp[:, None] * d


def check_path(
    trajectory: Trajectory,
    params: ArmParams,
    *,
    duration: float,
    min_sin_q2: float,
    payloads: tuple[Payload | None, ...] = (None,),
    samples: int = 2001,
) -> float:
    """Raise ``PathError`` unless the path stays reachable with |sin q2| >= ``min_sin_q2``.

    Checked for the arm ``params`` with each measured point in ``payloads`` (the bare tip and
    each grasped payload), at ``samples`` times over [0, duration]. Returns the smallest
    |sin(q2 + phi)| met along the path.
    """
    ts = np.linspace(0.0, duration, samples)
    x, _, _ = trajectory.sample(ts)
    if not np.all(np.isfinite(x)):
        raise PathError("the path is not finite")
    d2 = np.sum(x * x, axis=1)
    worst = 1.0
    for payload in payloads:
        r, _ = measured_point(params, payload)
        c = elbow_cosine(d2, params.L1, r)
        k = int(np.argmax(np.abs(c)))
        if abs(c[k]) > 1.0:
            raise PathError(
                f"the path leaves the workspace at t = {ts[k]:.3f} s: "
                f"|X| = {math.sqrt(d2[k]):.3f} m "
                f"outside [{abs(params.L1 - r):.3f}, {params.L1 + r:.3f}] m"
            )
        sin_min = math.sqrt(max(0.0, 1.0 - c[k] ** 2))
        if sin_min < min_sin_q2:
            raise PathError(
                f"the path comes within |sin q2| = {sin_min:.3f} of the elbow singularity at "
                f"t = {ts[k]:.3f} s (margin {min_sin_q2})"
            )
        worst = min(worst, sin_min)
    return worst
