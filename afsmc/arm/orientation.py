"""Orientations of a tool: rotation matrices, quaternions, roll-pitch-yaw, the SO(3) log and
exp maps, slerp, and the orientation error a pose task uses.

Conventions (world frame throughout): a rotation R maps tool-frame vectors to world vectors; a
quaternion is (w, x, y, z) with w >= 0 where it is chosen; roll-pitch-yaw (degrees) is the
fixed-axis x-y-z convention, R = Rz(yaw) Ry(pitch) Rx(roll); angular velocities are world-frame
(R_dot = [omega]x R).

**The orientation error** of a measured R against a desired R_d is the rotation vector

    e_o = log(R R_d^T)   (rad, world frame) = -log(R_d R^T),

the rotation that carries the target onto the tool, so that e_o plays the part of x - x_d in
the position task (e = x - x_d, s = e_dot + lambda e). It is exact at every angle below pi, not
only near zero: robosuite's cross-product error 1/2 sum(r_i x r_d,i) equals sin(theta) times the
axis and shrinks again past 90 degrees, and the vector part of a quaternion error equals
sin(theta/2) times the axis; the three agree to first order at e_o = 0 and part beyond it.
Its exact rate, for world angular velocities omega (tool) and omega_d (target), is

    d e_o / dt = J_l(e_o)^-1 (omega - E omega_d),   E = R R_d^T,

with J_l the left Jacobian of SO(3) (``error_rate``; tests/test_orientation.py holds it to
finite differences); at e_o = 0 it is omega - omega_d.

**A pointed axis** (the partial task, m = 5): only the direction u = R a of one tool-frame axis
a is controlled, the roll about it left free. Its coordinates are taken in the *target's
pointing frame* A_d = R_d Q (Q = ``axis_frame(a)``: its third column a, its first two across
it), so that they do not turn with the free roll: with w = A_d^T u the tool's direction seen
from it, the error is the rotation vector that carries u_d onto u,

    e_p = theta / sin(theta) (-w_y, w_x),   theta = atan2(|(w_x, w_y)|, w_z),

and the task velocity is T omega with T = (A_d^T (I - u u^T))[:2] (2, 3), the tool's angular
velocity across its axis: a turn about u changes nothing, so the rows T J_r of the Jacobian
leave the roll in the null space exactly. At e_p = 0 the rate of e_p is T (omega - omega_d);
the terms of second order (the target's turn, the roll times the swing) are left out, as the
pose task's rate omega - omega_d leaves out J_l(e_o)^-1.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["axis_frame", "error_rate", "exp_map", "exp_maps", "left_jacobian_inverse", "log_map",
           "log_maps",
           "matrix_of_quat", "matrix_of_rpy", "orientation_error", "pointing_error",
           "pointing_rows", "quat_of_matrix", "skew", "slerp"]

_SMALL = 1e-8  # rad: below it the series of the maps replace their closed forms


def skew(v: np.ndarray) -> np.ndarray:
    """[v]x, the matrix of v x (.), shape (3, 3)."""
    x, y, z = (float(c) for c in v)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def exp_map(w: np.ndarray) -> np.ndarray:
    """The rotation by the angle |w| about w / |w| (Rodrigues), shape (3, 3)."""
    w = np.asarray(w, dtype=float)
    theta = float(np.linalg.norm(w))
    K = skew(w)
    if theta < _SMALL:
        return np.eye(3) + K + 0.5 * K @ K
    return (np.eye(3) + math.sin(theta) / theta * K
            + (1.0 - math.cos(theta)) / theta**2 * K @ K)


def log_map(R: np.ndarray) -> np.ndarray:
    """The rotation vector w (rad) with exp_map(w) = R, |w| in [0, pi], shape (3,)."""
    R = np.asarray(R, dtype=float)
    cos = min(1.0, max(-1.0, 0.5 * (np.trace(R) - 1.0)))
    theta = math.acos(cos)
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])  # sin(theta) a
    if theta < _SMALL:
        return v
    if math.pi - theta > 1e-6:
        return theta / math.sin(theta) * v
    # near pi: sin(theta) ~ 0, the axis from the symmetric part R + R^T = 2 a a^T (1 - cos) + ...
    B = 0.5 * (R + R.T) - cos * np.eye(3)  # = (1 - cos) a a^T
    k = int(np.argmax(np.diag(B)))
    axis = B[:, k] / math.sqrt(max(B[k, k], 1e-300))
    if np.dot(axis, v) < 0.0:  # the sign that sin(theta) a still carries
        axis = -axis
    return theta * axis / np.linalg.norm(axis)


def left_jacobian_inverse(w: np.ndarray) -> np.ndarray:
    """J_l(w)^-1 of SO(3): d log(E) = J_l(w)^-1 delta for a left perturbation exp([delta]x) E
    of E = exp([w]x), shape (3, 3)."""
    w = np.asarray(w, dtype=float)
    theta = float(np.linalg.norm(w))
    K = skew(w)
    if theta < 1e-4:
        return np.eye(3) - 0.5 * K + K @ K / 12.0
    half = 0.5 * theta
    return np.eye(3) - 0.5 * K + (1.0 - half / math.tan(half)) / theta**2 * K @ K


def orientation_error(R: np.ndarray, R_d: np.ndarray) -> np.ndarray:
    """e_o = log(R R_d^T) (rad, world frame): the error of the tool's R against R_d."""
    return log_map(np.asarray(R, dtype=float) @ np.asarray(R_d, dtype=float).T)


def error_rate(R: np.ndarray, R_d: np.ndarray, omega: np.ndarray,
               omega_d: np.ndarray) -> np.ndarray:
    """d e_o / dt = J_l(e_o)^-1 (omega - R R_d^T omega_d) (rad/s) for world angular velocities
    of the tool (``omega``) and of the target (``omega_d``)."""
    E = np.asarray(R, dtype=float) @ np.asarray(R_d, dtype=float).T
    return left_jacobian_inverse(log_map(E)) @ (np.asarray(omega, dtype=float)
                                                - E @ np.asarray(omega_d, dtype=float))


def axis_frame(axis) -> np.ndarray:
    """Q (3, 3): a right-handed tool-frame basis whose third column is the unit ``axis`` (a
    coordinate axis keeps the tool's own: z gives I, x gives (y, z, x))."""
    a = np.asarray(axis, dtype=float)
    norm = float(np.linalg.norm(a))
    if a.shape != (3,) or not norm > 0.0:
        raise ValueError("axis: give a non-zero 3-vector")
    a = a / norm
    seed = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = seed - (seed @ a) * a
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(a, u), a])


def pointing_error(R: np.ndarray, R_d: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """e_p (2,) (rad): the turn that carries the target direction u_d = R_d Q e_z onto the
    tool's u = R Q e_z, in the target's pointing frame A_d = R_d Q (module docstring)."""
    w = (np.asarray(R_d, dtype=float) @ Q).T @ (np.asarray(R, dtype=float) @ Q[:, 2])
    s = math.hypot(w[0], w[1])
    if s < _SMALL:
        return np.array([math.pi, 0.0]) if w[2] < 0.0 else np.array([-w[1], w[0]])
    return math.atan2(s, w[2]) / s * np.array([-w[1], w[0]])


def pointing_rows(R: np.ndarray, R_d: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """T (2, 3) = (A_d^T (I - u u^T))[:2]: the pointed axis's task velocity T omega, and its
    Jacobian rows T J_r (module docstring)."""
    u = np.asarray(R, dtype=float) @ Q[:, 2]
    A_d = (np.asarray(R_d, dtype=float) @ Q)[:, :2]
    return A_d.T - np.outer(A_d.T @ u, u)


def matrix_of_quat(q: np.ndarray) -> np.ndarray:
    """The rotation of the quaternion (w, x, y, z) (normalised first), shape (3, 3)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def quat_of_matrix(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    w = log_map(R)
    theta = float(np.linalg.norm(w))
    if theta < _SMALL:
        return np.array([1.0, *(0.5 * w)]) / math.sqrt(1.0 + 0.25 * theta**2)
    return np.array([math.cos(0.5 * theta), *(math.sin(0.5 * theta) / theta * w)])


def matrix_of_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the angles in degrees (fixed axes x, y, z)."""
    r, p, y = (math.radians(a) for a in (roll, pitch, yaw))
    return (exp_map(np.array([0.0, 0.0, y])) @ exp_map(np.array([0.0, p, 0.0]))
            @ exp_map(np.array([r, 0.0, 0.0])))


def slerp(R0: np.ndarray, R1: np.ndarray, u: float) -> np.ndarray:
    """The rotation a fraction ``u`` of the way from R0 to R1 on the shortest arc:
    exp(u log(R1 R0^T)) R0 (world-frame interpolation, constant angular velocity in u)."""
    return exp_map(u * log_map(np.asarray(R1) @ np.asarray(R0).T)) @ np.asarray(R0)


def exp_maps(W: np.ndarray) -> np.ndarray:
    """``exp_map`` of each row of W (N, 3), shape (N, 3, 3), vectorised."""
    W = np.asarray(W, dtype=float)
    theta = np.linalg.norm(W, axis=1)
    K = np.zeros((len(W), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -W[:, 2], W[:, 1], -W[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = W[:, 2], -W[:, 1], W[:, 0]
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0, np.sin(safe) / safe)
    b = np.where(small, 0.5, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + a[:, None, None] * K + b[:, None, None] * (K @ K)


def log_maps(R: np.ndarray) -> np.ndarray:
    """``log_map`` of each rotation of R (N, 3, 3), shape (N, 3), vectorised (a rotation
    within 1e-6 rad of pi goes through ``log_map`` itself)."""
    R = np.asarray(R, dtype=float)
    cos = np.clip(0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    theta = np.arccos(cos)
    v = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0],
                        R[:, 1, 0] - R[:, 0, 1]], axis=1)
    near_pi = math.pi - theta <= 1e-6
    small = theta < _SMALL
    f = np.where(small | near_pi, 1.0, theta / np.sin(np.where(small | near_pi, 1.0, theta)))
    out = f[:, None] * v
    for k in np.flatnonzero(near_pi):
        out[k] = log_map(R[k])
    return out
