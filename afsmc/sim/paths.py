"""Desired tool paths in any task-space dimension: 3-D circles and figure eights in a plane
given by its normal, holds and minimum-jerk moves (``MinimumJerk`` of ``trajectories`` already
works in any dimension), with analytic first and second derivatives, shape (N, m) each."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from afsmc.sim.trajectories import Trajectory

__all__ = ["Circle3", "FigureEight3", "HoldPoint", "plane_basis"]


def plane_basis(normal) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (u, v) spanning the plane with this normal, v = n x u; u is world x
    projected into the plane (world y if the normal is nearly x): normal z gives u = x, v = y."""
    n = np.asarray(normal, dtype=float)
    norm = float(np.linalg.norm(n))
    if n.shape != (3,) or not norm > 0:
        raise ValueError("normal: must be a non-zero 3-vector")
    n = n / norm
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = a - (a @ n) * n
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


@dataclass(frozen=True)
class Circle3(Trajectory):
    """x_d = centre + radius (cos(w t + phase) u + sin(w t + phase) v), (u, v) = plane_basis."""

    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    radius: float
    period: float
    phase: float = 0.0

    def sample(self, t):
        u, v = plane_basis(self.normal)
        w = 2.0 * math.pi / self.period
        a = w * np.asarray(t, dtype=float) + self.phase
        c, s = np.cos(a)[:, None], np.sin(a)[:, None]
        r = self.radius
        x = np.asarray(self.centre, dtype=float) + r * (c * u + s * v)
        xd = r * w * (-s * u + c * v)
        xdd = -r * w * w * (c * u + s * v)
        return x, xd, xdd


@dataclass(frozen=True)
class FigureEight3(Trajectory):
    """Lissajous 1:2 in the plane of ``normal``: centre + a_u sin(w t) u + a_v sin(2 w t) v."""

    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    amplitude: tuple[float, float]
    period: float

    def sample(self, t):
        u, v = plane_basis(self.normal)
        w = 2.0 * math.pi / self.period
        t = np.asarray(t, dtype=float)[:, None]
        au, av = self.amplitude
        x = np.asarray(self.centre, dtype=float) + au * np.sin(w * t) * u \
            + av * np.sin(2 * w * t) * v
        xd = au * w * np.cos(w * t) * u + 2 * av * w * np.cos(2 * w * t) * v
        xdd = -au * w * w * np.sin(w * t) * u - 4 * av * w * w * np.sin(2 * w * t) * v
        return x, xd, xdd


@dataclass(frozen=True)
class HoldPoint(Trajectory):
    """Hold one point of any dimension."""

    point: tuple[float, ...]

    def sample(self, t):
        n = len(np.asarray(t))
        p = np.asarray(self.point, dtype=float)
        return np.tile(p, (n, 1)), np.zeros((n, p.size)), np.zeros((n, p.size))
