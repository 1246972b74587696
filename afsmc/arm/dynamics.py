"""The analytic dynamics of the two-link elbow arm: the one place for eq. (1)-(3) and (11)-(13).

Convention (docs/paper.md): q1 from the horizontal X0 axis, q2 relative to link 1, gravity along
-Y0, point masses at the link ends (paper "Point 5"). Shapes: q, qd (2,); matrices (2, 2);
vectors (2,). SI units. Kinematics (the measured point, J, Jdot qd, inverse kinematics) live in
``afsmc.arm.kinematics``; the paper's tip-frame closed forms (82)-(90) in
``afsmc.arm.closed_forms``.

Contents
- joint space, eq. (1)-(3): ``mass_matrix`` M(q), ``coriolis_matrix`` V(q, qd) (Christoffel form,
  so Mdot - 2V is skew), ``velocity_terms`` V qd, ``gravity`` G(q), ``bias`` = V qd + G;
- the task-space transform of eq. (11)-(13) for any J: ``task_space``, and the controllers' hot
  path ``task_space_model`` (written out on floats, held equal to its composition by a test);
- energy;
- the plant's effects beyond eq. (1) (``PlantEffects``: links as rods, armature, viscous
  damping) as an optional ``effects`` keyword, and ``forward_dynamics`` qdd with them. The
  default (None) is the paper's point-mass arm; the controllers' ``task_space_model`` never
  sees the effects: they are what the laws' model does not contain.

A grasped payload (``afsmc.arm.params.Payload``) adds a third point mass rigidly attached to
link 2 and moves the measured point; every function takes it as an optional argument.
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.arm.kinematics import (
    SINGULAR_SIN_Q2,
    SingularConfiguration,
    jacobian,
    jacobian_dot_qd,
    measured_point,
)
from afsmc.arm.params import ArmParams, Payload, PlantEffects

__all__ = [
    "bias",
    "coriolis_matrix",
    "distal_masses",
    "forward_dynamics",
    "gravity",
    "kinetic_energy",
    "mass_matrix",
    "passive_force",
    "potential_energy",
    "task_space",
    "task_space_model",
    "task_space_model_reference",
    "velocity_terms",
]


def distal_masses(
    params: ArmParams, payload: Payload | None, effects: PlantEffects | None = None
) -> list[tuple[float, float, float]]:
    """Masses rigidly attached to link 2, as (mass, r, phi) of their centres about the elbow:
    link 2's (at L2, or at L2 / 2 for a rod) and a payload's."""
    r2 = 0.5 * params.L2 if _rods(effects) else params.L2
    masses = [(params.m2, r2, 0.0)]
    if payload is not None and payload.mass > 0:
        r, phi = payload.polar(params.L2)
        masses.append((payload.mass, r, phi))
    return masses


def _rods(effects: PlantEffects | None) -> bool:
    return effects is not None and effects.rods


def _link1(params: ArmParams, effects: PlantEffects | None) -> tuple[float, float]:
    """(r1, I1c): link 1's centre of mass from the shoulder (m) and its inertia about it
    (kg m^2): (L1, 0) for a point mass, (L1 / 2, m1 L1^2 / 12) for a rod."""
    if _rods(effects):
        return 0.5 * params.L1, params.m1 * params.L1 * params.L1 / 12.0
    return params.L1, 0.0


def _link2_inertia(params: ArmParams, effects: PlantEffects | None) -> float:
    """Link 2's inertia about its centre of mass (kg m^2): 0, or m2 L2^2 / 12 for a rod."""
    return params.m2 * params.L2 * params.L2 / 12.0 if _rods(effects) else 0.0


# ---------------------------------------------------------------- joint space, eq. (1)-(3)
def mass_matrix(q: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
                effects: PlantEffects | None = None) -> np.ndarray:
    """Joint-space inertia M(q) (kg m^2), shape (2, 2): sum of m_i J_i^T J_i over the masses'
    centres, plus the rods' own inertias and the armature (``effects``; default: none)."""
    L1 = params.L1
    q2 = float(q[1])
    r1, I1 = _link1(params, effects)
    I2 = _link2_inertia(params, effects)
    a1, a2 = effects.armature if effects is not None else (0.0, 0.0)
    m11 = params.m1 * r1 * r1 + I1 + I2 + a1
    m12 = I2
    m22 = I2 + a2
    for m, r, phi in distal_masses(params, payload, effects):
        c = math.cos(q2 + phi)
        m11 += m * (L1 * L1 + r * r + 2.0 * L1 * r * c)
        m12 += m * (r * r + L1 * r * c)
        m22 += m * r * r
    return np.array([[m11, m12], [m12, m22]])


def _coriolis_coefficient(q: np.ndarray, params: ArmParams, payload: Payload | None,
                          effects: PlantEffects | None = None) -> float:
    """h(q2) = -sum m L1 r sin(q2 + phi) over link 2's masses (kg m^2): V = h [[qd2, qd1 + qd2],
    [-qd1, 0]]."""
    q2 = float(q[1])
    return -sum(m * params.L1 * r * math.sin(q2 + phi) for m, r, phi in
                distal_masses(params, payload, effects))


def coriolis_matrix(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
    effects: PlantEffects | None = None,
) -> np.ndarray:
    """Coriolis/centrifugal matrix V(q, qd) (kg m^2/s), shape (2, 2), Christoffel form."""
    h = _coriolis_coefficient(q, params, payload, effects)
    qd1, qd2 = float(qd[0]), float(qd[1])
    return np.array([[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0.0]])


def velocity_terms(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
    effects: PlantEffects | None = None,
) -> np.ndarray:
    """V(q, qd) qd (N m), shape (2,)."""
    h = _coriolis_coefficient(q, params, payload, effects)
    qd1, qd2 = float(qd[0]), float(qd[1])
    return np.array([h * (2.0 * qd1 * qd2 + qd2 * qd2), -h * qd1 * qd1])


def gravity(q: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
            effects: PlantEffects | None = None) -> np.ndarray:
    """Gravity torque G(q) (N m), shape (2,)."""
    q1, q2 = float(q[0]), float(q[1])
    g, L1 = params.g, params.L1
    r1, _ = _link1(params, effects)
    c1 = math.cos(q1)
    g1 = params.m1 * g * r1 * c1
    g2 = 0.0
    for m, r, phi in distal_masses(params, payload, effects):
        ct = math.cos(q1 + q2 + phi)
        g1 += m * g * (L1 * c1 + r * ct)
        g2 += m * g * r * ct
    return np.array([g1, g2])


def bias(
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
    effects: PlantEffects | None = None,
) -> np.ndarray:
    """h(q, qd) = V(q, qd) qd + G(q) (N m), shape (2,); MuJoCo's ``qfrc_bias``."""
    return (velocity_terms(q, qd, params, payload, effects=effects)
            + gravity(q, params, payload, effects=effects))


def passive_force(qd: np.ndarray, effects: PlantEffects | None = None) -> np.ndarray:
    """Viscous joint damping -d qd (N m), shape (2,); MuJoCo's ``qfrc_passive`` (no springs)."""
    if effects is None:
        return np.zeros(2)
    d1, d2 = effects.joint_damping
    return np.array([-d1 * float(qd[0]), -d2 * float(qd[1])])


def forward_dynamics(
    q: np.ndarray, qd: np.ndarray, tau: np.ndarray, params: ArmParams,
    payload: Payload | None = None, *, effects: PlantEffects | None = None,
) -> np.ndarray:
    """qdd = M(q)^-1 (tau - V qd - G - D qd) (rad/s^2), eq. (1) with the plant's rods, armature
    and viscous damping. Friction loss has no closed form (a constraint in MuJoCo): refused."""
    if effects is not None and effects.has_friction:
        raise ValueError("joint_friction: friction loss is a constraint force; the analytic "
                         "model cannot include it")
    rhs = tau - bias(q, qd, params, payload, effects=effects) + passive_force(qd, effects)
    return np.linalg.solve(mass_matrix(q, params, payload, effects=effects), rhs)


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
    for m, r, phi in distal_masses(params, payload):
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
    r, phi = measured_point(params, payload)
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
    q: np.ndarray, qd: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
    effects: PlantEffects | None = None,
) -> float:
    """T = 1/2 qd^T M(q) qd (J)."""
    qd = np.asarray(qd, dtype=float)
    return 0.5 * float(qd @ mass_matrix(q, params, payload, effects=effects) @ qd)


def potential_energy(q: np.ndarray, params: ArmParams, payload: Payload | None = None, *,
                     effects: PlantEffects | None = None) -> float:
    """U = sum m_i g y_i (J) over the masses' centres, zero at the height of the base."""
    q1, q2 = float(q[0]), float(q[1])
    r1, _ = _link1(params, effects)
    y1 = params.L1 * math.sin(q1)
    u = params.m1 * params.g * r1 * math.sin(q1)
    for m, r, phi in distal_masses(params, payload, effects):
        u += m * params.g * (y1 + r * math.sin(q1 + q2 + phi))
    return u
