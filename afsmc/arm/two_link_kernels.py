"""The paper's two-link arm as its controller believes it, on plain floats: the closed forms of
``afsmc.arm.dynamics.task_space_model`` (eq. 1-6, 11-12) and of the nominal tip kinematics,
for the compiled engine (``afsmc.arm.task_model.TwoLinkNominal`` is their readable twin, held
equal to the last bit by tests/test_engine_kernels.py).

``pack(par, params, payload)`` writes the nominal arm into ``par[0:SIZE]``: L1, m1, g, the
number of distal point masses and (m, r, phi) of each (``dynamics.distal_masses``), the
measured point (r, phi) of ``kinematics.measured_point`` and the singularity threshold.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from afsmc.arm.kinematics import SINGULAR_SIN_Q2, measured_point
from afsmc.arm.numpy_math import fma
from afsmc.arm.params import ArmParams, Payload

__all__ = ["SIZE", "nominal_tip", "pack", "task_space_into", "task_space_model"]

SIZE = 13
SINGULAR = 12


def pack(par, params: ArmParams, payload: Payload | None) -> None:
    """Write the nominal arm into par[0:SIZE]."""
    from afsmc.arm.dynamics import distal_masses

    masses = distal_masses(params, payload)
    par[:SIZE] = 0.0
    par[0], par[1], par[2], par[3] = params.L1, params.m1, params.g, len(masses)
    for i, (m, r, phi) in enumerate(masses):
        par[4 + 3 * i: 7 + 3 * i] = m, r, phi
    par[10], par[11] = measured_point(params, payload)
    par[SINGULAR] = SINGULAR_SIN_Q2


@nb.njit(cache=True, inline="always")
def mv2(m00, m01, m10, m11, x0, x1):
    """numpy's M @ x for a 2x2 M (BLAS dgemv)."""
    return fma(m00, x0, m01 * x1), fma(m10, x0, m11 * x1)


@nb.njit(cache=True, inline="always")
def task_space_model(par, q1, q2, qd1, qd2):
    """dynamics.task_space_model on floats: (det J, a, b, c, d, Mx11, Mx12, Mx22, H1, H2) with
    J = [[a, b], [c, d]]; det is checked by the caller."""
    L1, g = par[0], par[2]
    c1, s1 = math.cos(q1), math.sin(q1)
    m11, m12, m22 = par[1] * L1 * L1, 0.0, 0.0
    hv = 0.0
    g1, g2 = par[1] * g * L1 * c1, 0.0
    for i in range(int(par[3])):
        m, r, phi = par[4 + 3 * i], par[5 + 3 * i], par[6 + 3 * i]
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
    r, phi = par[10], par[11]
    th = q1 + q2 + phi
    st, ct = math.sin(th), math.cos(th)
    a, b, c, d = -L1 * s1 - r * st, -r * st, L1 * c1 + r * ct, r * ct
    w = qd1 + qd2
    jd1 = -L1 * c1 * qd1 * qd1 - r * ct * w * w
    jd2 = -L1 * s1 * qd1 * qd1 - r * st * w * w
    det = a * d - b * c
    if not abs(det) > par[SINGULAR] * math.hypot(a, c) * math.hypot(b, d):
        return det, a, b, c, d, 0.0, 0.0, 0.0, 0.0, 0.0
    i11, i12, i21, i22 = d / det, -b / det, -c / det, a / det
    p11, p12 = m11 * i11 + m12 * i21, m11 * i12 + m12 * i22
    p21, p22 = m12 * i11 + m22 * i21, m12 * i12 + m22 * i22
    x11, x12 = i11 * p11 + i21 * p21, i11 * p12 + i21 * p22
    x22 = i12 * p12 + i22 * p22
    H1 = i11 * h1 + i21 * h2 - (x11 * jd1 + x12 * jd2)
    H2 = i12 * h1 + i22 * h2 - (x12 * jd1 + x22 * jd2)
    return det, a, b, c, d, x11, x12, x22, H1, H2


@nb.njit(cache=True)
def nominal_tip(par, q1, q2, qd1, qd2):
    """kinematics.tip_position and jacobian @ qd of the nominal model (feedback nominal_fk)."""
    L1, r, phi = par[0], par[10], par[11]
    th = q1 + q2 + phi
    x1 = L1 * math.cos(q1) + r * math.cos(th)
    x2 = L1 * math.sin(q1) + r * math.sin(th)
    st, ct = math.sin(th), math.cos(th)
    v1, v2 = mv2(-L1 * math.sin(q1) - r * st, -r * st, L1 * math.cos(q1) + r * ct, r * ct,
                 qd1, qd2)
    return x1, x2, v1, v2


@nb.njit(cache=True, inline="always")
def task_space_into(npar, q, qd, fk, x, xd, J, Mx, Hx):
    """``task_space_model`` into the arrays J, Mx, Hx (2, 2), (2, 2), (2,) (and, with ``fk``,
    ``nominal_tip`` into x, xd), for the compiled engine; returns det J when the pose is
    singular (the readable model raises SingularConfiguration there), else nan."""
    if fk:
        x[0], x[1], xd[0], xd[1] = nominal_tip(npar, q[0], q[1], qd[0], qd[1])
    det, J[0, 0], J[0, 1], J[1, 0], J[1, 1], Mx[0, 0], Mx[0, 1], Mx[1, 1], Hx[0], Hx[1] = \
        task_space_model(npar, q[0], q[1], qd[0], qd[1])
    Mx[1, 0] = Mx[0, 1]
    if not abs(det) > npar[SINGULAR] * math.hypot(J[0, 0], J[1, 0]) * \
            math.hypot(J[0, 1], J[1, 1]):
        return det
    return np.nan
