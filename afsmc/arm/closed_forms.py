"""The paper's closed forms (82)-(90) in the tip frame {3}, with its misprints corrected.

A checked cross-reference, not used by the controllers: the tests hold each equal to the generic
transform J^-T M J^-1 with the tip-frame Jacobian (90). The corrections are in docs/paper.md:
(82) M_x[0, 0] = m2 + m1 / sin^2 q2 (printed m1 + m1 / sin^2 q2); (84) a bracket restored;
(88) G_x = [m1 g c1 / s2 + m2 g s12, m2 g c12] (printed with sin q1 sin q2, cos q1 cos q2).
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.arm.kinematics import SINGULAR_SIN_Q2, SingularConfiguration
from afsmc.arm.params import ArmParams

__all__ = [
    "paper_gravity_x",
    "paper_jacobian_tip_frame",
    "paper_mass_matrix_x",
    "paper_velocity_terms_x",
]


def _sin_q2(q: np.ndarray) -> float:
    s2 = math.sin(float(q[1]))
    if abs(s2) < SINGULAR_SIN_Q2:
        raise SingularConfiguration(f"|sin q2| = {abs(s2):.3g} < {SINGULAR_SIN_Q2}")
    return s2


def paper_jacobian_tip_frame(q: np.ndarray, params: ArmParams) -> np.ndarray:
    """Eq. (90): J in the frame {3} of link 2's tip, R(q1 + q2)^T 0J (m/rad), shape (2, 2)."""
    q2 = float(q[1])
    L1, L2 = params.L1, params.L2
    return np.array([[L1 * math.sin(q2), 0.0], [L1 * math.cos(q2) + L2, L2]])


def paper_mass_matrix_x(q: np.ndarray, params: ArmParams) -> np.ndarray:
    """Eq. (82), corrected (docs/paper.md): M_x = diag(m2 + m1 / sin^2 q2, m2) in {3} (kg)."""
    s2 = _sin_q2(q)
    return np.array([[params.m2 + params.m1 / (s2 * s2), 0.0], [0.0, params.m2]])


def paper_velocity_terms_x(q: np.ndarray, qd: np.ndarray, params: ArmParams) -> np.ndarray:
    """Eq. (83)-(87) with the bracket of (84) restored: V_x(q, qd) qd in {3} (N), shape (2,)."""
    s2 = _sin_q2(q)
    c2 = math.cos(float(q[1]))
    qd1, qd2 = float(qd[0]), float(qd[1])
    L1, L2, m1, m2 = params.L1, params.L2, params.m1, params.m2
    v1 = (
        -(m2 * L1 * c2 + m2 * L2) * qd1 * qd1
        - m2 * L2 * qd2 * qd2
        - (2.0 * m2 * L2 + m2 * L1 * c2 + m1 * L1 * c2 / (s2 * s2)) * qd1 * qd2
    )
    v2 = m2 * L1 * s2 * qd1 * qd1 + m2 * L1 * s2 * qd1 * qd2
    return np.array([v1, v2])


def paper_gravity_x(q: np.ndarray, params: ArmParams) -> np.ndarray:
    """Eq. (88), corrected (docs/paper.md): G_x = [m1 g c1/s2 + m2 g s12, m2 g c12] in {3} (N)."""
    s2 = _sin_q2(q)
    q1, q2 = float(q[0]), float(q[1])
    g = params.g
    return np.array(
        [
            params.m1 * g * math.cos(q1) / s2 + params.m2 * g * math.sin(q1 + q2),
            params.m2 * g * math.cos(q1 + q2),
        ]
    )
