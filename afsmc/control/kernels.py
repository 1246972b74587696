"""The built-in laws as numba kernels: what the compiled engine runs, on plain floats.

Each law's equations are written once, readably, in its numpy class (``smc``, ``fsmc``,
``adaptive_fuzzy``, ``shahnazi``, ``classic``); this module repeats them on floats, in the
numpy code's order of operations, so that a kernel step equals ``controller.step`` to the last
bits (tests/test_engine_kernels.py holds them equal over random states and whole runs).
Two details of numpy's arithmetic are reproduced: a 2x2 matrix times a vector goes through
BLAS ``dgemv``, which rounds ``M[i,0] x0 + M[i,1] x1`` as ``fma(M[i,0], x0, M[i,1] x1)`` on
FMA hardware (``_fma``), and a sum over an axis is numpy's pairwise sum (``_sum``). Where the
hardware rounds differently, or numpy's ``exp`` differs from libm's in the last bit, the two
differ by rounding (~1e-15 relative), which the tests bound.

``pack(controller)`` turns a controller into (law code, parameter vector ``par``, state); the
adaptive state is the controller's own flat ``state`` array, same layout, same labels.
``law_step`` is one control step: it reads the measurement and the reference, writes F, tau,
s and the law's terms and advances the state in place; it returns False at a singular J.

``par`` layout: the nominal model (``NOMINAL`` entries, ``pack_nominal``), then the law's
gains from ``LAW0`` on (see each packer).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from afsmc.arm.kinematics import SINGULAR_SIN_Q2, measured_point
from afsmc.arm.params import ArmParams, Payload
from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80
from afsmc.control.base import TaskSpaceController
from afsmc.control.classic import ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

__all__ = ["CODES", "LAW0", "MAX_RULES", "NOMINAL", "law_step", "pack", "pack_nominal",
           "supports"]

SMC19_, SMC36_, BOUNDARY_, FSMC_, AFSMC61_, AFSMC80_, SHAHNAZI_, CT_, STA_ = range(9)
#: the law code of each built-in law class (exact class: a subclass may change the law)
CODES: dict[type[TaskSpaceController], int] = {
    SMC19: SMC19_, SMC36: SMC36_, SMCBoundary: BOUNDARY_, FSMC: FSMC_, AFSMC61: AFSMC61_,
    AFSMC80: AFSMC80_, Shahnazi: SHAHNAZI_, ComputedTorque: CT_, SuperTwisting: STA_}
NOMINAL = 16  # par[0:16]: L1, m1, g, masses, (m, r, phi) x 2, r, phi, lambda (2), dt, singular
LAW0 = NOMINAL
MAX_RULES = 128  # numpy's pairwise sum is reproduced for up to 128 terms
PATCHABLE = ("step", "force", "rate", "model", "sliding", "rho", "robust", "switching",
             "nullspace")


def supports(controller: TaskSpaceController) -> bool:
    """Has this controller a kernel (a built-in law, not a subclass that may differ, on the
    paper arm's closed forms)?"""
    from afsmc.arm.task_model import TwoLinkNominal

    code = CODES.get(type(controller))
    if code is None or any(name in vars(controller) for name in PATCHABLE):
        return False  # another class, or a method replaced on this object: not the kernel's law
    if not isinstance(controller.nominal, TwoLinkNominal):
        return False  # the kernels hold the two-link closed forms, not another arm's model
    rules: Any = getattr(controller, "rules", None) or getattr(controller, "M", 0)
    size = rules if isinstance(rules, int) else rules.size
    return size <= MAX_RULES


def pack_nominal(par: np.ndarray, nominal: ArmParams, payload: Payload | None, lam: np.ndarray,
                 dt: float) -> None:
    """Write the nominal model into par[0:NOMINAL] (the point masses of dynamics.distal_masses
    and the measured point of kinematics.measured_point)."""
    from afsmc.arm.dynamics import distal_masses

    masses = distal_masses(nominal, payload)
    par[:NOMINAL] = 0.0
    par[0], par[1], par[2], par[3] = nominal.L1, nominal.m1, nominal.g, len(masses)
    for i, (m, r, phi) in enumerate(masses):
        par[4 + 3 * i: 7 + 3 * i] = m, r, phi
    par[10], par[11] = measured_point(nominal, payload)
    par[12], par[13] = lam
    par[14], par[15] = dt, SINGULAR_SIN_Q2


def pack(controller: TaskSpaceController) -> tuple[int, np.ndarray, np.ndarray]:
    """(law code, par, state copy) of a built-in controller; KeyError for any other."""
    code = CODES[type(controller)]
    c: Any = controller  # the gains of the law class that ``code`` names
    law: list[float] = []
    beta = list(np.ravel(getattr(c, "beta", np.zeros((2, 2)))))
    if code == SMC19_:
        law = [*c.K]
    elif code in (SMC36_, BOUNDARY_):
        law = [*c.K, *beta, *(c.phi if code == BOUNDARY_ else (1.0, 1.0))]
    elif code == FSMC_:
        law = [*c.K, *beta, c.half_width]
    elif code in (AFSMC61_, AFSMC80_):
        robust = ([*c.Gamma, 1.0 if c.gamma_mode == "tanh" else 0.0, c.gamma_width]
                  if code == AFSMC80_ else [0.0, 0.0, 0.0, 1.0])
        law = [*beta, *c.delta, *robust, c.rules.size, *c.rules.centres.ravel(),
               *c.rules.widths.ravel()]
    elif code == SHAHNAZI_:
        law = [*beta, *c.delta, *c.delta_c, *c.delta_w, *c.gamma_p, *c.gamma_i, c.zeta_min, c.M]
    elif code == CT_:
        law = [*c.Kp, *c.Kd]
    elif code == STA_:
        law = [*beta, *c.k1, *c.k2]
    par = np.zeros(NOMINAL + len(law))
    pack_nominal(par, c.nominal.params, c.nominal.payload, c.lam, c.dt)
    par[NOMINAL:] = law
    return code, par, np.array(c.state, dtype=float)


# ---------------------------------------------------------------- numpy's arithmetic
@intrinsic
def _fma_intrinsic(typingctx, a, b, c):
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        dbl = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(dbl, [dbl] * 3),
                                            "llvm.fma.f64")
        return builder.call(fn, args)

    return sig, codegen


@nb.njit(cache=True, inline="always")
def _fma(a, b, c):
    """a b + c rounded once (BLAS dgemv's rounding of a 2x2 product, see the docstring)."""
    return _fma_intrinsic(a, b, c)


@nb.njit(cache=True, inline="always")
def _mv(m00, m01, m10, m11, x0, x1):
    """numpy's M @ x for a 2x2 M (BLAS dgemv)."""
    return _fma(m00, x0, m01 * x1), _fma(m10, x0, m11 * x1)


@nb.njit(cache=True, inline="always")
def _sum(a, n):
    """numpy's add.reduce of a[0:n] (pairwise: sequential below 8 terms, 8 lanes up to 128)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = a[j]
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[i]
        i += 1
    return res


@nb.njit(cache=True, inline="always")
def _sign(v):
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return v  # 0.0, -0.0 or nan, as np.sign


@nb.njit(cache=True, inline="always")
def _basis(s, cen, wid, m, psi):
    """Eq. (60) on one axis, as fuzzy.normalized_basis: psi[0:m] = mu / sum mu."""
    for j in range(m):
        z = (s - cen[j]) / wid[j]
        psi[j] = math.exp(-z * z)
    tot = _sum(psi, m)
    if tot > 1e-300:
        for j in range(m):
            psi[j] = psi[j] / tot
    else:  # every Gaussian underflowed: the nearest rule takes the whole weight
        best, jb = np.inf, 0
        for j in range(m):
            dj = abs(s - cen[j])
            if dj < best:
                best, jb = dj, j
        for j in range(m):
            psi[j] = 0.0
        psi[jb] = 1.0


@nb.njit(cache=True, inline="always")
def _dot(a, b, m, tmp):
    """numpy's (a * b).sum() over m terms."""
    for j in range(m):
        tmp[j] = a[j] * b[j]
    return _sum(tmp, m)


# ---------------------------------------------------------------- the nominal model
@nb.njit(cache=True)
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
    if not abs(det) > par[15] * math.hypot(a, c) * math.hypot(b, d):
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
    v1, v2 = _mv(-L1 * math.sin(q1) - r * st, -r * st, L1 * math.cos(q1) + r * ct, r * ct,
                 qd1, qd2)
    return x1, x2, v1, v2


# ---------------------------------------------------------------- one control step
@nb.njit(cache=True)
def law_step(code, par, st, q1, q2, qd1, qd2, x1, x2, xd1, xd2, xr1, xr2, vr1, vr2, ar1, ar2,
             out, terms, scratch):
    """One step of law ``code``: out[0:7] = F (2), tau (2), s (2), det J; terms (3, 2);
    the state ``st`` advances in place (after F used the old state). scratch: (8, MAX_RULES).
    Returns False at a singular Jacobian (out[6] = det J), True otherwise."""
    det, a, b, c, d, x11, x12, x22, H1, H2 = task_space_model(par, q1, q2, qd1, qd2)
    out[6] = det
    if not abs(det) > par[15] * math.hypot(a, c) * math.hypot(b, d):
        return False
    lam1, lam2, dt = par[12], par[13], par[14]
    # base.sliding, eq. (14)-(17), (20)
    e1, e2 = x1 - xr1, x2 - xr2
    ed1, ed2 = xd1 - vr1, xd2 - vr2
    s1, s2 = ed1 + lam1 * e1, ed2 + lam2 * e2
    r1, r2 = ar1 - lam1 * ed1, ar2 - lam2 * ed2
    Fh1, Fh2 = _mv(x11, x12, x12, x22, r1, r2)
    Fh1, Fh2 = Fh1 + H1, Fh2 + H2
    p = par[LAW0:]
    if code == SMC19_:  # eq. (19)
        sw1, sw2 = p[0] * _sign(s1), p[1] * _sign(s2)
        F1, F2 = Fh1 - sw1, Fh2 - sw2
        terms[0, 0], terms[0, 1] = sw1, sw2
    elif code in (SMC36_, BOUNDARY_, FSMC_):
        dm1, dm2 = _mv(p[2], p[3], p[4], p[5], s1, s2)  # beta s
        if code == FSMC_:  # eq. (47)-(54)
            Fp1, Fp2 = Fh1 + p[0] - dm1, Fh2 + p[1] - dm2
            Fn1, Fn2 = Fh1 - p[0] - dm1, Fh2 - p[1] - dm2
            hw2 = 2.0 * p[6]
            u1 = min(max(s1 / hw2 + 0.5, 0.0), 1.0) if s1 == s1 else s1
            u2 = min(max(s2 / hw2 + 0.5, 0.0), 1.0) if s2 == s2 else s2
            z1 = 1.0 - 2.0 * u1 * u1 if u1 <= 0.5 else 2.0 * (u1 - 1.0) * (u1 - 1.0)
            z2 = 1.0 - 2.0 * u2 * u2 if u2 <= 0.5 else 2.0 * (u2 - 1.0) * (u2 - 1.0)
            f21, f22 = 1.0 - z1, 1.0 - z2
            F1 = (z1 * Fp1 + f21 * Fn1) / (z1 + f21)
            F2 = (z2 * Fp2 + f22 * Fn2) / (z2 + f22)
            terms[0, 0], terms[0, 1] = Fp1, Fp2
            terms[1, 0], terms[1, 1] = Fn1, Fn2
            terms[2, 0], terms[2, 1] = z1 / (z1 + f21), z2 / (z2 + f22)
        else:
            if code == SMC36_:  # eq. (36)
                sw1, sw2 = p[0] * _sign(s1), p[1] * _sign(s2)
            else:  # boundary layer: K sat(s / phi)
                v1, v2 = s1 / p[6], s2 / p[7]
                sw1 = p[0] * (-1.0 if v1 < -1.0 else (1.0 if v1 > 1.0 else v1))
                sw2 = p[1] * (-1.0 if v2 < -1.0 else (1.0 if v2 > 1.0 else v2))
            F1, F2 = Fh1 - sw1 - dm1, Fh2 - sw2 - dm2
            terms[0, 0], terms[0, 1] = sw1, sw2
            terms[1, 0], terms[1, 1] = dm1, dm2
    elif code in (AFSMC61_, AFSMC80_):  # eq. (61), (80), rate (77)
        dm1, dm2 = _mv(p[0], p[1], p[2], p[3], s1, s2)
        M = int(p[10])
        cen, wid = p[11:11 + 2 * M], p[11 + 2 * M:11 + 4 * M]
        psi1, psi2, tmp = scratch[0], scratch[1], scratch[2]
        _basis(s1, cen[:M], wid[:M], M, psi1)
        _basis(s2, cen[M:], wid[M:], M, psi2)
        rho1, rho2 = _dot(st[:M], psi1, M, tmp), _dot(st[M:2 * M], psi2, M, tmp)
        if code == AFSMC80_:
            if p[8] == 0.0:
                rb1, rb2 = p[6] * _sign(s1), p[7] * _sign(s2)
            else:
                rb1, rb2 = p[6] * math.tanh(s1 / p[9]), p[7] * math.tanh(s2 / p[9])
            F1, F2 = Fh1 - rb1 - rho1 - dm1, Fh2 - rb2 - rho2 - dm2
            terms[1, 0], terms[1, 1] = rb1, rb2
            terms[2, 0], terms[2, 1] = dm1, dm2
        else:
            F1, F2 = Fh1 - rho1 - dm1, Fh2 - rho2 - dm2
            terms[1, 0], terms[1, 1] = dm1, dm2
        terms[0, 0], terms[0, 1] = rho1, rho2
        k1, k2 = p[4] * s1, p[5] * s2
        for j in range(M):
            st[j] = st[j] + dt * (k1 * psi1[j])
            st[M + j] = st[M + j] + dt * (k2 * psi2[j])
    elif code == SHAHNAZI_:
        F1, F2 = _shahnazi(p, st, s1, s2, Fh1, Fh2, dt, terms, scratch)
    elif code == CT_:  # computed torque
        pd1, pd2 = -p[2] * ed1 - p[0] * e1, -p[3] * ed2 - p[1] * e2
        F1, F2 = _mv(x11, x12, x12, x22, ar1 + pd1, ar2 + pd2)
        F1, F2 = F1 + H1, F2 + H2
        terms[0, 0], terms[0, 1] = pd1, pd2
    else:  # super-twisting
        dm1, dm2 = _mv(p[0], p[1], p[2], p[3], s1, s2)
        tw1 = p[4] * math.sqrt(abs(s1)) * _sign(s1)
        tw2 = p[5] * math.sqrt(abs(s2)) * _sign(s2)
        v1, v2 = st[0], st[1]
        F1, F2 = Fh1 - dm1 - tw1 + v1, Fh2 - dm2 - tw2 + v2
        terms[0, 0], terms[0, 1] = tw1, tw2
        terms[1, 0], terms[1, 1] = v1, v2
        terms[2, 0], terms[2, 1] = dm1, dm2
        st[0] = st[0] + dt * (-p[6] * _sign(s1))
        st[1] = st[1] + dt * (-p[7] * _sign(s2))
    out[0], out[1] = F1, F2
    out[2] = _fma(c, F2, a * F1)  # J^T F: numpy's product of a transposed view (dgemv "T")
    out[3] = _fma(d, F2, b * F1)
    out[4], out[5] = s1, s2
    return True


@nb.njit(cache=True)
def _shahnazi(p, st, s1, s2, Fh1, Fh2, dt, terms, scratch):
    """Shahnazi.force, .rate and the projection of .step (state [eta, c, zeta, kP, kI, z])."""
    dm1, dm2 = _mv(p[0], p[1], p[2], p[3], s1, s2)
    M = int(p[15])
    n = 2 * M
    tmp = scratch[2]
    rho = np.empty(2)
    sv = (s1, s2)
    for i in range(2):
        eta, c, zeta = st[i * M:(i + 1) * M], st[n + i * M:n + (i + 1) * M], \
            st[2 * n + i * M:2 * n + (i + 1) * M]
        _basis(sv[i], c, zeta, M, scratch[i])
        rho[i] = _dot(eta, scratch[i], M, tmp)
    pi1 = st[3 * n] * s1 + st[3 * n + 2] * st[3 * n + 4]
    pi2 = st[3 * n + 1] * s2 + st[3 * n + 3] * st[3 * n + 5]
    F1, F2 = Fh1 - dm1 - rho[0] - pi1, Fh2 - dm2 - rho[1] - pi2
    terms[0, 0], terms[0, 1] = rho[0], rho[1]
    terms[1, 0], terms[1, 1] = pi1, pi2
    terms[2, 0], terms[2, 1] = dm1, dm2
    # rate, from the state before the update; then state += dt rate and the projection
    rate = scratch[3]
    for i in range(2):
        s, psi = sv[i], scratch[i]
        for j in range(M):
            e, c, zeta = st[i * M + j], st[n + i * M + j], st[2 * n + i * M + j]
            dd = s - c
            common = (e - rho[i]) * psi[j]
            rate[i * M + j] = p[4 + i] * s * psi[j]
            rate[n + i * M + j] = p[6 + i] * s * common * 2.0 * dd / (zeta * zeta)
            rate[2 * n + i * M + j] = (p[8 + i] * s * common * 2.0 * dd * dd
                                       / math.pow(zeta, 3.0))
        rate[3 * n + i] = p[10 + i] * s * s
        rate[3 * n + 2 + i] = p[12 + i] * s * st[3 * n + 4 + i]
        rate[3 * n + 4 + i] = s
    for j in range(3 * n + 6):
        st[j] = st[j] + dt * rate[j]
    for j in range(2 * n, 3 * n):
        st[j] = st[j] if st[j] >= p[14] or st[j] != st[j] else p[14]
    for j in range(3 * n, 3 * n + 4):
        st[j] = st[j] if st[j] >= 0.0 or st[j] != st[j] else 0.0
    return F1, F2
