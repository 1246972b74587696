"""Desired tool orientations R_d(t) with their world angular velocity and acceleration, and a
pose path: a position path of today with one of them.

Every orientation path maps times t (N,) to (R_d (N, 3, 3), omega_d (N, 3) rad/s, alpha_d
(N, 3) rad/s^2), world frame (``afsmc.arm.orientation``'s conventions):

- ``FixedOrientation(R)``: held;
- ``Slerp(R0, R1, move_time, t0)``: the shortest arc from R0 to R1 on a minimum-jerk time law
  (rest to rest), held at its ends;
- ``Turn(R0, axis, rate)``: a turn about a world axis at a constant rate (rad/s);
- ``LookAt(point, position, up)``: the tool's z axis pointed from the desired tool position at
  a world point, its x axis as close to ``up`` x z as the pointing allows; its rates by
  central differences of the closed-form frame (step ``LOOK_AT_STEP``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from afsmc.arm import orientation as ori
from afsmc.sim.trajectories import Trajectory

__all__ = ["FixedOrientation", "LookAt", "OrientationPath", "PosePath", "Slerp", "Turn"]

LOOK_AT_STEP = 1e-4  # s: the central difference of a look-at frame's rates


class OrientationPath(ABC):
    """A desired tool orientation against time."""

    @abstractmethod
    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R_d (N, 3, 3), omega_d (N, 3), alpha_d (N, 3)) at the times ``t`` (N,)."""


@dataclass(frozen=True)
class FixedOrientation(OrientationPath):
    R: np.ndarray

    def sample(self, t):
        n = len(np.asarray(t))
        return np.tile(np.asarray(self.R, dtype=float), (n, 1, 1)), np.zeros((n, 3)), \
            np.zeros((n, 3))


@dataclass(frozen=True)
class Slerp(OrientationPath):
    R0: np.ndarray
    R1: np.ndarray
    move_time: float
    t0: float = 0.0

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        w = ori.log_map(np.asarray(self.R1) @ np.asarray(self.R0).T)  # the whole turn (rad)
        tau = np.clip((t - self.t0) / self.move_time, 0.0, 1.0)
        inside = ((t > self.t0) & (t < self.t0 + self.move_time)).astype(float)
        p = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        dp = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.move_time * inside
        ddp = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.move_time**2 * inside
        R = ori.exp_maps(p[:, None] * w) @ np.asarray(self.R0, dtype=float)
        return R, dp[:, None] * w, ddp[:, None] * w


@dataclass(frozen=True)
class Turn(OrientationPath):
    R0: np.ndarray
    axis: tuple[float, float, float]
    rate: float  # rad/s

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        a = np.asarray(self.axis, dtype=float)
        a = a / np.linalg.norm(a)
        R = ori.exp_maps(self.rate * t[:, None] * a) @ np.asarray(self.R0, dtype=float)
        return R, np.tile(self.rate * a, (len(t), 1)), np.zeros((len(t), 3))


def look_at_frames(positions: np.ndarray, point: np.ndarray, up: np.ndarray) -> np.ndarray:
    """The frames (N, 3, 3) whose z axis points from each of ``positions`` (N, 3) at
    ``point``, x along up x z (across the line of sight where up lies along it)."""
    z = np.asarray(point, dtype=float) - np.asarray(positions, dtype=float)
    z = z / np.linalg.norm(z, axis=1, keepdims=True)
    x = np.cross(np.asarray(up, dtype=float), z)
    along = np.linalg.norm(x, axis=1) < 1e-9
    if along.any():
        other = np.where(np.abs(z[along, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        x[along] = np.cross(other, z[along])
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=2)


@dataclass(frozen=True)
class LookAt(OrientationPath):
    point: tuple[float, float, float]
    position: Trajectory  # the tool's desired position path
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def _frames(self, t: np.ndarray) -> np.ndarray:
        return look_at_frames(self.position.sample(t)[0], self.point, self.up)

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        h = LOOK_AT_STEP
        R, ahead, back = self._frames(t), self._frames(t + h), self._frames(t - h)
        T = np.swapaxes  # the transposes of a stack of frames
        omega = ori.log_maps(ahead @ T(back, 1, 2)) / (2 * h)
        w_ahead = ori.log_maps(ahead @ T(R, 1, 2)) / h
        w_back = ori.log_maps(R @ T(back, 1, 2)) / h
        return R, omega, (w_ahead - w_back) / h


@dataclass(frozen=True)
class PosePath(Trajectory):
    """A pose path: ``position`` (a position path of m = 3) and ``orientation``; with a
    tool-frame ``axis`` the partial task of that axis pointed, its roll free (m = 5).

    As a ``Trajectory`` it gives the law's reference in the task's coordinates: a pose (m = 6)
    x_d = [p_d, 0], xd_d = [v_d, omega_d], xdd_d = [a_d, alpha_d], the orientation part
    relative to the desired frame itself (the measured one enters as the error
    log(R R_d^T), ``afsmc.arm.orientation``); a pointed axis (m = 5) x_d = [p_d, 0, 0] and the
    target's rates across the axis in its own pointing frame, (A_d^T omega_d)[:2] with
    A_d = R_d Q.
    ``frames(t)`` gives R_d (N, 3, 3); ``measure`` turns a tool frame into the coordinates."""

    position: Trajectory
    orientation: OrientationPath
    axis: tuple[float, float, float] | None = None

    @property
    def m(self) -> int:
        """The task's axes: 6 (a pose) or 5 (a pointed axis)."""
        return 6 if self.axis is None else 5

    @property
    def axis_frame(self) -> np.ndarray | None:
        """Q (3, 3) of the pointed axis (``afsmc.arm.orientation.axis_frame``), or None."""
        return None if self.axis is None else ori.axis_frame(self.axis)

    def sample(self, t):
        x, xd, xdd = self.position.sample(t)
        R_d, omega, alpha = self.orientation.sample(t)
        if self.axis is not None:  # rates across the axis, in A_d = R_d Q
            A_d = R_d @ self.axis_frame
            omega = np.einsum("nij,ni->nj", A_d, omega)[:, :2]
            alpha = np.einsum("nij,ni->nj", A_d, alpha)[:, :2]
        return (np.hstack([x, np.zeros_like(omega)]), np.hstack([xd, omega]),
                np.hstack([xdd, alpha]))

    def frames(self, t: np.ndarray) -> np.ndarray:
        """R_d at the times ``t``, shape (N, 3, 3)."""
        return self.orientation.sample(t)[0]

    def measure(self, R: np.ndarray, omega: np.ndarray, R_d: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """The orientation coordinates of a tool frame R (3, 3) turning at omega (3,) (world)
        against R_d: (log(R R_d^T), omega) on a pose, (e_p, T omega) on a pointed axis."""
        Q = self.axis_frame
        if Q is None:
            return ori.orientation_error(R, R_d), np.asarray(omega, dtype=float)
        return ori.pointing_error(R, R_d, Q), ori.pointing_rows(R, R_d, Q) @ omega


def turn_angle(R0: np.ndarray, R1: np.ndarray) -> float:
    """The angle (rad) of the shortest turn from R0 to R1."""
    return float(np.linalg.norm(ori.log_map(np.asarray(R1) @ np.asarray(R0).T)))

