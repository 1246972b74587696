"""Kinematics of the two-link elbow arm: the measured point, its position, Jacobian and Jdot qd.

X = (x, y) is the base-frame position of the measured point: the link-2 tip, or the contact
point of a grasped payload, at distance r and angle phi from link 2 about the elbow. Eq. (5)-(6)
of the paper; shapes q, qd (2,), J (2, 2); SI units. ``elbow_cosine`` is the law of cosines that
the inverse kinematics and the path check share.
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.arm.params import ArmParams, Payload

__all__ = [
    "SINGULAR_SIN_Q2",
    "SingularConfiguration",
    "Unreachable",
    "elbow_cosine",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot_qd",
    "link_points",
    "manipulability_sin",
    "measured_point",
    "tip_position",
]


#: Below this |sin(q2 + phi)| the Jacobian of the measured point is treated as singular:
#: its inverse, and with it M_x and H_x, grow like 1/sin^2 and 1/sin (eq. 82, 88).
SINGULAR_SIN_Q2 = 1e-3


class SingularConfiguration(ArithmeticError):
    """The arm is at (or numerically at) the elbow singularity, where J has no inverse."""


class Unreachable(ValueError):
    """A task-space point lies outside the arm's annular workspace."""


def measured_point(params: ArmParams, payload: Payload | None) -> tuple[float, float]:
    """The measured point (link-2 tip or payload contact point) as (r, phi) about the elbow."""
    if payload is None:
        return params.L2, 0.0
    return payload.polar(params.L2)


def manipulability_sin(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> float:
    """sin(q2 + phi) of the measured point: det(J) / (L1 r). Zero at the elbow singularity."""
    _, phi = measured_point(params, payload)
    return math.sin(float(q[1]) + phi)


def tip_position(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Base-frame position X(q) of the measured point (m), shape (2,)."""
    q1, q2 = float(q[0]), float(q[1])
    r, phi = measured_point(params, payload)
    th = q1 + q2 + phi
    return np.array(
        [params.L1 * math.cos(q1) + r * math.cos(th), params.L1 * math.sin(q1) + r * math.sin(th)]
    )


def jacobian(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Base-frame Jacobian 0J(q) = dX/dq of the measured point (m/rad), shape (2, 2)."""
    q1, q2 = float(q[0]), float(q[1])
    r, phi = measured_point(params, payload)
    th = q1 + q2 + phi
    L1 = params.L1
    st, ct = math.sin(th), math.cos(th)
    return np.array([[-L1 * math.sin(q1) - r * st, -r * st], [L1 * math.cos(q1) + r * ct, r * ct]])


def jacobian_dot_qd(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> np.ndarray:
    """Jdot(q, qd) qd (m/s^2), shape (2,): the tip acceleration at zero joint acceleration."""
    q1, q2 = float(q[0]), float(q[1])
    qd1, qd2 = float(qd[0]), float(qd[1])
    r, phi = measured_point(params, payload)
    th = q1 + q2 + phi
    w = qd1 + qd2
    L1 = params.L1
    return np.array(
        [
            -L1 * math.cos(q1) * qd1 * qd1 - r * math.cos(th) * w * w,
            -L1 * math.sin(q1) * qd1 * qd1 - r * math.sin(th) * w * w,
        ]
    )


def inverse_kinematics(
    x: np.ndarray, params: ArmParams, payload: Payload | None = None, *, elbow: int = 1
) -> np.ndarray:
    """Joint angles (rad), shape (2,), that put the measured point at X = x (m).

    ``elbow=+1`` picks sin(q2 + phi) > 0, ``-1`` the mirrored solution. Raises ``Unreachable``.
    """
    r, phi = measured_point(params, payload)
    L1 = params.L1
    px, py = float(x[0]), float(x[1])
    c = elbow_cosine(px * px + py * py, L1, r)
    if not -1.0 <= c <= 1.0:
        raise Unreachable(
            f"point ({px:.3f}, {py:.3f}) m is outside the workspace "
            f"{abs(L1 - r):.3f} m <= |X| <= {L1 + r:.3f} m"
        )
    psi = elbow * math.acos(c)  # psi = q2 + phi
    q1 = math.atan2(py, px) - math.atan2(r * math.sin(psi), L1 + r * math.cos(psi))
    return np.array([q1, psi - phi])


def elbow_cosine(d2, L1: float, r: float):
    """cos(q2 + phi) that puts the measured point at squared distance ``d2`` (m^2) from the base
    (law of cosines); a float or an array like ``d2``. Outside [-1, 1]: unreachable."""
    return (d2 - L1 * L1 - r * r) / (2.0 * L1 * r)


def link_points(q: np.ndarray, params: ArmParams) -> tuple[np.ndarray, np.ndarray]:
    """Base-frame elbow and link-2 tip positions (m) for joint angles ``q`` (N, 2) (rad):
    two (N, 2) arrays. The drawing of the arm (the log's 3D scene, the animation) uses them."""
    q = np.asarray(q, dtype=float).reshape(-1, 2)
    q1, q12 = q[:, 0], q[:, 0] + q[:, 1]
    elbow = params.L1 * np.column_stack([np.cos(q1), np.sin(q1)])
    tip = elbow + params.L2 * np.column_stack([np.cos(q12), np.sin(q12)])
    return elbow, tip
