"""The analytic model of the two-link elbow arm: the one place for kinematics and dynamics.

Convention (shared/paper/NOTES.md): q1 from the horizontal X0 axis, q2 relative to link 1,
gravity along -Y0, point masses at the link ends (paper "Point 5"). Task-space coordinates
X = (x, y) are the base-frame position of the measured point (the link-2 tip, or the contact
point of a grasped payload). Shapes: q, qd (2,); matrices (2, 2); vectors (2,). SI units.

Contents
- joint space, eq. (1)-(3): ``mass_matrix`` M(q), ``coriolis_matrix`` V(q, qd) (Christoffel form,
  so Mdot - 2V is skew), ``velocity_terms`` V qd, ``gravity`` G(q), ``bias`` = V qd + G;
- kinematics, eq. (5)-(6): ``tip_position`` x(q), ``jacobian`` 0J(q), ``jacobian_dot_qd`` Jdot qd;
- the task-space transform of eq. (11)-(13) for any J: ``task_space``;
- the paper's closed forms (82)-(90) in the tip frame {3}, misprints corrected (NOTES.md):
  ``paper_jacobian_tip_frame``, ``paper_mass_matrix_x``, ``paper_velocity_terms_x``,
  ``paper_gravity_x`` — a checked cross-reference, not used by the controllers;
- energy, inverse kinematics.

A grasped payload (``afsmc.params.Payload``) adds a third point mass rigidly attached to link 2
and moves the measured point; every function takes it as an optional argument.
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.params import ArmParams, Payload

__all__ = [
    "SINGULAR_SIN_Q2",
    "SingularConfiguration",
    "Unreachable",
    "bias",
    "coriolis_matrix",
    "gravity",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot_qd",
    "kinetic_energy",
    "manipulability_sin",
    "mass_matrix",
    "paper_gravity_x",
    "paper_jacobian_tip_frame",
    "paper_mass_matrix_x",
    "paper_velocity_terms_x",
    "potential_energy",
    "task_space",
    "task_space_model",
    "task_space_model_reference",
    "tip_position",
    "velocity_terms",
]

#: Below this |sin(q2 + phi)| the Jacobian of the measured point is treated as singular:
#: its inverse, and with it M_x and H_x, grow like 1/sin^2 and 1/sin (eq. 82, 88).
SINGULAR_SIN_Q2 = 1e-3


class SingularConfiguration(ArithmeticError):
    """The arm is at (or numerically at) the elbow singularity, where J has no inverse."""


class Unreachable(ValueError):
    """A task-space point lies outside the arm's annular workspace."""


def _distal_masses(params: ArmParams, payload: Payload | None) -> list[tuple[float, float, float]]:
    """Point masses rigidly attached to link 2, as (mass, r, phi) about the elbow."""
    masses = [(params.m2, params.L2, 0.0)]
    if payload is not None and payload.mass > 0:
        r, phi = payload.polar(params.L2)
        masses.append((payload.mass, r, phi))
    return masses


def _measured_point(params: ArmParams, payload: Payload | None) -> tuple[float, float]:
    """The measured point (link-2 tip or payload contact point) as (r, phi) about the elbow."""
    if payload is None:
        return params.L2, 0.0
    return payload.polar(params.L2)


def manipulability_sin(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> float:
    """sin(q2 + phi) of the measured point: det(J) / (L1 r). Zero at the elbow singularity."""
    _, phi = _measured_point(params, payload)
    return math.sin(float(q[1]) + phi)


# ---------------------------------------------------------------- joint space, eq. (1)-(3)
def mass_matrix(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Joint-space inertia M(q) (kg m^2), shape (2, 2): sum of m_i J_i^T J_i over point masses."""
    L1 = params.L1
    q2 = float(q[1])
    m11 = params.m1 * L1 * L1
    m12 = 0.0
    m22 = 0.0
    for m, r, phi in _distal_masses(params, payload):
        c = math.cos(q2 + phi)
        m11 += m * (L1 * L1 + r * r + 2.0 * L1 * r * c)
        m12 += m * (r * r + L1 * r * c)
        m22 += m * r * r
    return np.array([[m11, m12], [m12, m22]])


def _coriolis_coefficient(q: np.ndarray, params: ArmParams, payload: Payload | None) -> float:
    """h(q2) = -sum m L1 r sin(q2 + phi) over link 2's masses (kg m^2): V = h [[qd2, qd1 + qd2],
    [-qd1, 0]]."""
    q2 = float(q[1])
    return -sum(m * params.L1 * r * math.sin(q2 + phi) for m, r, phi in
                _distal_masses(params, payload))


def coriolis_matrix(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> np.ndarray:
    """Coriolis/centrifugal matrix V(q, qd) (kg m^2/s), shape (2, 2), Christoffel form."""
    h = _coriolis_coefficient(q, params, payload)
    qd1, qd2 = float(qd[0]), float(qd[1])
    return np.array([[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0.0]])


def velocity_terms(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> np.ndarray:
    """V(q, qd) qd (N m), shape (2,)."""
    h = _coriolis_coefficient(q, params, payload)
    qd1, qd2 = float(qd[0]), float(qd[1])
    return np.array([h * (2.0 * qd1 * qd2 + qd2 * qd2), -h * qd1 * qd1])


def gravity(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Gravity torque G(q) (N m), shape (2,)."""
    q1, q2 = float(q[0]), float(q[1])
    g, L1 = params.g, params.L1
    c1 = math.cos(q1)
    g1 = params.m1 * g * L1 * c1
    g2 = 0.0
    for m, r, phi in _distal_masses(params, payload):
        ct = math.cos(q1 + q2 + phi)
        g1 += m * g * (L1 * c1 + r * ct)
        g2 += m * g * r * ct
    return np.array([g1, g2])


def bias(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> np.ndarray:
    """h(q, qd) = V(q, qd) qd + G(q) (N m), shape (2,); MuJoCo's ``qfrc_bias``."""
    return velocity_terms(q, qd, params, payload) + gravity(q, params, payload)


# ---------------------------------------------------------------- kinematics, eq. (5)-(6)
def tip_position(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Base-frame position X(q) of the measured point (m), shape (2,)."""
    q1, q2 = float(q[0]), float(q[1])
    r, phi = _measured_point(params, payload)
    th = q1 + q2 + phi
    return np.array(
        [params.L1 * math.cos(q1) + r * math.cos(th), params.L1 * math.sin(q1) + r * math.sin(th)]
    )


def jacobian(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> np.ndarray:
    """Base-frame Jacobian 0J(q) = dX/dq of the measured point (m/rad), shape (2, 2)."""
    q1, q2 = float(q[0]), float(q[1])
    r, phi = _measured_point(params, payload)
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
    r, phi = _measured_point(params, payload)
    th = q1 + q2 + phi
    w = qd1 + qd2
    L1 = params.L1
    return np.array(
        [
            -L1 * math.cos(q1) * qd1 * qd1 - r * math.cos(th) * w * w,
            -L1 * math.sin(q1) * qd1 * qd1 - r * math.sin(th) * w * w,
        ]
    )


# ---------------------------------------------------------------- task space, eq. (11)-(13)
def task_space(
    J: np.ndarray, M: np.ndarray, h: np.ndarray, Jdot_qd: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (11)-(12) for any square J: M_x = J^-T M J^-1, H_x = J^-T h - M_x Jdot qd.

    Shapes: J, M (2, 2); h, Jdot_qd (2,). Returns (M_x (2, 2) in kg, H_x (2,) in N), so that
    M q̈ + h = J^T F is M_x Ẍ + H_x = F. Raises ``SingularConfiguration`` when J is singular.
    """
    (a, b), (c, d) = J.tolist()
    det = a * d - b * c
    scale = math.hypot(a, c) * math.hypot(b, d)
    if not abs(det) > SINGULAR_SIN_Q2 * scale:
        raise SingularConfiguration(f"Jacobian is singular (|det J| = {abs(det):.3g})")
    J_inv = np.array([[d, -b], [-c, a]]) / det  # the 2x2 adjugate over det (np.linalg.inv's
    # answer, without its ~15 µs of dispatch per call)
    M_x = J_inv.T @ M @ J_inv
    H_x = J_inv.T @ h - M_x @ Jdot_qd
    return M_x, H_x


def task_space_model(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(J, M_x, H_x) of the measured point in the base frame, from eq. (11)-(12).

    H_x = V_x qd + G_x excludes the disturbance T_dX, which no model knows. The controllers
    call this once per step, so it is written out on floats: the same sums as ``mass_matrix``,
    ``bias``, ``jacobian``, ``jacobian_dot_qd`` and ``task_space`` (the reference, held equal by
    a test), in a fifth of their time.
    """
    q1, q2 = float(q[0]), float(q[1])
    qd1, qd2 = float(qd[0]), float(qd[1])
    L1, g = params.L1, params.g
    c1, s1 = math.cos(q1), math.sin(q1)
    # joint space, eq. (1)-(3): M, h = V qd + G, summed over the point masses
    m11, m12, m22 = params.m1 * L1 * L1, 0.0, 0.0
    hv = 0.0  # V's coefficient: -sum m L1 r sin(q2 + phi)
    g1, g2 = params.m1 * g * L1 * c1, 0.0
    for m, r, phi in _distal_masses(params, payload):
        c = math.cos(q2 + phi)
        m11 += m * (L1 * L1 + r * r + 2.0 * L1 * r * c)
        m12 += m * (r * r + L1 * r * c)
        m22 += m * r * r
        hv -= m * L1 * r * math.sin(q2 + phi)
        ct = math.cos(q1 + q2 + phi)
        g1 += m * g * (L1 * c1 + r * ct)
        g2 += m * g * r * ct
    h1 = hv * (2.0 * qd1 * qd2 + qd2 * qd2) + g1
    h2 = -hv * qd1 * qd1 + g2
    # kinematics of the measured point, eq. (5)-(6): J = [[a, b], [c, d]], Jdot qd
    r, phi = _measured_point(params, payload)
    th = q1 + q2 + phi
    st, ct = math.sin(th), math.cos(th)
    a, b, c, d = -L1 * s1 - r * st, -r * st, L1 * c1 + r * ct, r * ct
    w = qd1 + qd2
    jd1 = -L1 * c1 * qd1 * qd1 - r * ct * w * w
    jd2 = -L1 * s1 * qd1 * qd1 - r * st * w * w
    # eq. (11)-(12): M_x = J^-T M J^-1, H_x = J^-T h - M_x Jdot qd
    det = a * d - b * c
    if not abs(det) > SINGULAR_SIN_Q2 * math.hypot(a, c) * math.hypot(b, d):
        raise SingularConfiguration(f"Jacobian is singular (|det J| = {abs(det):.3g})")
    i11, i12, i21, i22 = d / det, -b / det, -c / det, a / det  # J^-1
    p11, p12 = m11 * i11 + m12 * i21, m11 * i12 + m12 * i22  # P = M J^-1
    p21, p22 = m12 * i11 + m22 * i21, m12 * i12 + m22 * i22
    x11, x12 = i11 * p11 + i21 * p21, i11 * p12 + i21 * p22  # M_x = J^-T P
    x22 = i12 * p12 + i22 * p22
    H1 = i11 * h1 + i21 * h2 - (x11 * jd1 + x12 * jd2)
    H2 = i12 * h1 + i22 * h2 - (x12 * jd1 + x22 * jd2)
    return np.array([[a, b], [c, d]]), np.array([[x11, x12], [x12, x22]]), np.array([H1, H2])


def task_space_model_reference(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``task_space_model`` composed from its parts, eq. (1)-(6) then (11)-(12)."""
    J = jacobian(q, params, payload)
    M_x, H_x = task_space(
        J,
        mass_matrix(q, params, payload),
        bias(q, qd, params, payload),
        jacobian_dot_qd(q, qd, params, payload),
    )
    return J, M_x, H_x


# ---------------------------------------------------------------- energy
def kinetic_energy(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None
) -> float:
    """T = 1/2 qd^T M(q) qd (J)."""
    qd = np.asarray(qd, dtype=float)
    return 0.5 * float(qd @ mass_matrix(q, params, payload) @ qd)


def potential_energy(q: np.ndarray, params: ArmParams, payload: Payload | None = None) -> float:
    """U = sum m_i g y_i (J), zero at the height of the base."""
    q1, q2 = float(q[0]), float(q[1])
    y1 = params.L1 * math.sin(q1)
    u = params.m1 * params.g * y1
    for m, r, phi in _distal_masses(params, payload):
        u += m * params.g * (y1 + r * math.sin(q1 + q2 + phi))
    return u


# ---------------------------------------------------------------- inverse kinematics
def inverse_kinematics(
    x: np.ndarray, params: ArmParams, payload: Payload | None = None, *, elbow: int = 1
) -> np.ndarray:
    """Joint angles (rad), shape (2,), that put the measured point at X = x (m).

    ``elbow=+1`` picks sin(q2 + phi) > 0, ``-1`` the mirrored solution. Raises ``Unreachable``.
    """
    r, phi = _measured_point(params, payload)
    L1 = params.L1
    px, py = float(x[0]), float(x[1])
    d2 = px * px + py * py
    c = (d2 - L1 * L1 - r * r) / (2.0 * L1 * r)
    if not -1.0 <= c <= 1.0:
        raise Unreachable(
            f"point ({px:.3f}, {py:.3f}) m is outside the workspace "
            f"{abs(L1 - r):.3f} m <= |X| <= {L1 + r:.3f} m"
        )
    psi = elbow * math.acos(c)  # psi = q2 + phi
    q1 = math.atan2(py, px) - math.atan2(r * math.sin(psi), L1 + r * math.cos(psi))
    return np.array([q1, psi - phi])


# ---------------------------------------------------------------- paper closed forms, {3} frame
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
    """Eq. (82), corrected (NOTES.md): M_x = diag(m2 + m1 / sin^2 q2, m2) in {3} (kg)."""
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
    """Eq. (88), corrected (NOTES.md): G_x = [m1 g c1/s2 + m2 g s12, m2 g c12] in {3} (N)."""
    s2 = _sin_q2(q)
    q1, q2 = float(q[0]), float(q[1])
    g = params.g
    return np.array(
        [
            params.m1 * g * math.cos(q1) / s2 + params.m2 * g * math.sin(q1 + q2),
            params.m2 * g * math.cos(q1 + q2),
        ]
    )
