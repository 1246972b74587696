"""The arm laws as numba kernels: what the compiled arm engine runs, on plain arrays.

Each law's equations are written once, readably, in its numpy class (``smc``, ``fsmc``,
``adaptive_fuzzy``, ``shahnazi``, ``classic``); this module repeats them per task axis, in the same order
of operations, so that a kernel step equals ``law.step`` to rounding (tests/
test_arm_engine.py holds them equal to 1e-12 over random states and whole runs). Unlike the
paper arm's kernels (``kernels``) the bits are not reproduced: numpy's m x m products go
through BLAS, these through loops, so the two differ in the last bits, and a chattering law
(sgn(s)) may part from the readable loop after many steps. The validator reruns a log on the
engine that made it (``info["engine"]``), so that rerun is exact.

``pack_arm(law)`` turns a law on an arm's MuJoCo nominal model into (law code, parameter vector ``par``, state copy);
``arm_law_step`` is one control step on the task-space model that
``afsmc.arm.task_kernels.task_space`` forms.

``par`` layout: ``HEADER`` = [m, n, dt, kp, kd, rcond, M (rules per axis, or 0)], then
lambda (m), the posture (n), then the law's gains (see ``pack_arm``).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from afsmc.arm.task_kernels import matvec, mv, tmatvec
from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80
from afsmc.control.base import TaskSpaceController
from afsmc.control.classic import ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.kernels import _sign  # np.sign on a float, one definition
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

__all__ = ["ARM_CODES", "HEADER", "arm_law_step", "pack_arm", "posture_vector", "supports_arm"]

SMC19_, SMC36_, BOUNDARY_, FSMC_, AFSMC61_, AFSMC80_, SHAHNAZI_, CT_, STA_ = range(9)
#: the law code of each built-in arm law class (exact class: a subclass may change the law)
ARM_CODES: dict[type[TaskSpaceController], int] = {
    SMC19: SMC19_, SMC36: SMC36_, SMCBoundary: BOUNDARY_, FSMC: FSMC_, AFSMC61: AFSMC61_,
    AFSMC80: AFSMC80_, Shahnazi: SHAHNAZI_, ComputedTorque: CT_, SuperTwisting: STA_}
HEADER = 7
PATCHABLE = ("step", "force", "rate", "model", "sliding", "nullspace", "switching", "rho",
             "robust")


def supports_arm(law: TaskSpaceController) -> bool:
    """Has this law a kernel (a built-in law, no method replaced on the object, on MuJoCo's
    nominal model of an arm)?"""
    from afsmc.arm.task_model import NominalArm

    return (type(law) in ARM_CODES and not any(name in vars(law) for name in PATCHABLE)
            and isinstance(law.nominal, NominalArm))


def pack_arm(law: TaskSpaceController) -> tuple[int, np.ndarray, np.ndarray]:
    """(law code, par, state copy) of a built-in arm law; KeyError for any other."""
    code = ARM_CODES[type(law)]
    c: Any = law
    M = 0
    gains: list[float] = []
    beta = list(np.ravel(getattr(c, "beta", np.zeros(0))))
    if code == SMC19_:
        gains = [*c.K]
    elif code in (SMC36_, BOUNDARY_, FSMC_):
        gains = [*c.K, *beta]
        if code == BOUNDARY_:
            gains += [*c.phi]
        elif code == FSMC_:
            gains += [c.half_width]
    elif code in (AFSMC61_, AFSMC80_):
        M = c.rules.size
        robust = ([*c.Gamma, 1.0 if c.gamma_mode == "tanh" else 0.0, c.gamma_width]
                  if code == AFSMC80_ else [0.0] * c.m + [0.0, 1.0])  # (61) has no Gamma
        gains = [*beta, *c.delta, *robust, *c.rules.centres.ravel(), *c.rules.widths.ravel()]
    elif code == SHAHNAZI_:
        M = c.M
        gains = [*beta, *c.delta, *c.delta_c, *c.delta_w, *c.gamma_p, *c.gamma_i, c.zeta_min]
    elif code == CT_:
        gains = [*c.Kp, *c.Kd]
    else:
        gains = [*beta, *c.k1, *c.k2]
    head = [c.m, c.n, c.dt, c.kp, c.kd, c.rcond, M, *c.lam, *c.posture]
    return code, np.array(head + gains, dtype=float), np.array(c.state, dtype=float)


@nb.njit(cache=True)
def _basis(s, cen, wid, M, psi):
    """Eq. (60) on one axis, as fuzzy.normalized_basis: psi = mu / sum mu."""
    tot = 0.0
    for j in range(M):
        z = (s - cen[j]) / wid[j]
        psi[j] = math.exp(-z * z)
        tot += psi[j]
    if tot > 1e-300:
        for j in range(M):
            psi[j] = psi[j] / tot
    else:  # every Gaussian underflowed: the nearest rule takes the whole weight
        jb = 0
        for j in range(M):
            if abs(s - cen[j]) < abs(s - cen[jb]):
                jb = j
        psi[:M] = 0.0
        psi[jb] = 1.0


@nb.njit(cache=True)
def arm_law_step(code, par, st, q, qd, x, xd, xr, vr, ar, J, Mx, Hx, NT, Mv, h, F, tau, s,
                 terms, null, lv, psi, rate):
    """One step of arm law ``code`` (``ArmLaw.step``): F (m), tau (n), s (m), terms (3, m)
    and the posture term ``null`` (n), written in place; the state ``st`` advances (after F
    used the old state). ``Mv`` = M_hat (kp (posture - q) - kd qd) (n,), from ``posture_vector``
    through MuJoCo; ``h`` = h_hat (n,), used as scratch (overwritten). Scratch: ``lv`` (5, m),
    ``psi`` (m, M) and ``rate`` (the state's size)."""
    m, n, dt, M = int(par[0]), int(par[1]), par[2], int(par[6])
    lam = par[HEADER:HEADER + m]
    i = HEADER + m + n
    e, ed, xr_dd, Fh, dm = lv[0], lv[1], lv[2], lv[3], lv[4]
    for a in range(m):
        e[a], ed[a] = x[a] - xr[a], xd[a] - vr[a]
        s[a] = ed[a] + lam[a] * e[a]
        xr_dd[a] = ar[a] - lam[a] * ed[a]
    mv(Mx, xr_dd, Fh)
    for a in range(m):
        Fh[a] += Hx[a]
    terms[:, :] = 0.0
    if code == CT_:
        Kp, Kd = par[i:i + m], par[i + m:i + 2 * m]
        for a in range(m):
            terms[0, a] = -Kd[a] * ed[a] - Kp[a] * e[a]
            xr_dd[a] = ar[a] + terms[0, a]
        mv(Mx, xr_dd, F)
        for a in range(m):
            F[a] += Hx[a]
    elif code == SMC19_:
        for a in range(m):
            terms[0, a] = par[i + a] * _sign(s[a])
            F[a] = Fh[a] - terms[0, a]
    elif code in (SMC36_, BOUNDARY_, FSMC_):
        Kg = par[i:i + m]
        matvec(par[i + m:i + m + m * m], s, dm)
        j = i + m + m * m
        for a in range(m):
            if code == FSMC_:
                Fp, Fn = Fh[a] + Kg[a] - dm[a], Fh[a] - Kg[a] - dm[a]
                u = min(max(s[a] / (2.0 * par[j]) + 0.5, 0.0), 1.0) if s[a] == s[a] else s[a]
                f1 = 1.0 - 2.0 * u * u if u <= 0.5 else 2.0 * (u - 1.0) * (u - 1.0)
                f2 = 1.0 - f1
                F[a] = (f1 * Fp + f2 * Fn) / (f1 + f2)
                terms[0, a], terms[1, a], terms[2, a] = Fp, Fn, f1 / (f1 + f2)
            else:
                if code == SMC36_:
                    sw = Kg[a] * _sign(s[a])
                else:
                    v = s[a] / par[j + a]
                    sw = Kg[a] * (-1.0 if v < -1.0 else (1.0 if v > 1.0 else v))
                F[a] = Fh[a] - sw - dm[a]
                terms[0, a], terms[1, a] = sw, dm[a]
    elif code in (AFSMC61_, AFSMC80_):
        matvec(par[i:i + m * m], s, dm)
        j = i + m * m
        delta, Gamma, tanh_mode, width = par[j:j + m], par[j + m:j + 2 * m], par[j + 2 * m], \
            par[j + 2 * m + 1]
        cen, wid = par[j + 2 * m + 2:j + 2 * m + 2 + m * M], par[j + 2 * m + 2 + m * M:]
        for a in range(m):
            _basis(s[a], cen[a * M:(a + 1) * M], wid[a * M:(a + 1) * M], M, psi[a])
            rho = 0.0
            for r in range(M):
                rho += st[a * M + r] * psi[a, r]
            if code == AFSMC61_:  # eq. (61): no robust term
                F[a] = Fh[a] - rho - dm[a]
                terms[0, a], terms[1, a] = rho, dm[a]
            else:  # eq. (80)
                rb = Gamma[a] * (math.tanh(s[a] / width) if tanh_mode else _sign(s[a]))
                F[a] = Fh[a] - rb - rho - dm[a]
                terms[0, a], terms[1, a], terms[2, a] = rho, rb, dm[a]
        for a in range(m):
            for r in range(M):
                st[a * M + r] = st[a * M + r] + dt * (delta[a] * s[a] * psi[a, r])
    elif code == SHAHNAZI_:
        _shahnazi(par, st, i, m, M, s, Fh, dt, F, terms, dm, psi, xr_dd, rate)
    else:  # super-twisting
        matvec(par[i:i + m * m], s, dm)
        j = i + m * m
        for a in range(m):
            tw = par[j + a] * math.sqrt(abs(s[a])) * _sign(s[a])
            F[a] = Fh[a] - dm[a] - tw + st[a]
            terms[0, a], terms[1, a], terms[2, a] = tw, st[a], dm[a]
        for a in range(m):
            st[a] = st[a] + dt * (-par[j + m + a] * _sign(s[a]))
    if n == m:
        null[:] = 0.0
    else:
        for j in range(n):
            h[j] = Mv[j] + h[j]  # h is the engine's scratch copy of h_hat
        mv(NT, h, null)
    tmatvec(J, F, tau)
    for j in range(n):
        tau[j] += null[j]


@nb.njit(cache=True)
def posture_vector(par, q, qd, out):
    """kp (posture - q) - kd qd (1/s^2 rad), the vector M_hat multiplies in the posture
    term."""
    m, n, kp, kd = int(par[0]), int(par[1]), par[3], par[4]
    posture = par[HEADER + m:HEADER + m + n]
    for j in range(n):
        out[j] = kp * (posture[j] - q[j]) - kd * qd[j]


@nb.njit(cache=True)
def _shahnazi(par, st, i, m, M, s, Fh, dt, F, terms, dm, psi, rho, rate):
    """ShahnaziArm.force, .rate and the projection of .step (state [eta, c, zeta, kP, kI,
    z]); ``dm``, ``psi``, ``rho``, ``rate``: scratch."""
    matvec(par[i:i + m * m], s, dm)
    j = i + m * m
    delta, delta_c, delta_w = par[j:j + m], par[j + m:j + 2 * m], par[j + 2 * m:j + 3 * m]
    gamma_p, gamma_i, zeta_min = par[j + 3 * m:j + 4 * m], par[j + 4 * m:j + 5 * m], \
        par[j + 5 * m]
    N = m * M
    for a in range(m):
        _basis(s[a], st[N + a * M:N + (a + 1) * M], st[2 * N + a * M:2 * N + (a + 1) * M], M,
               psi[a])
        acc = 0.0
        for r in range(M):
            acc += st[a * M + r] * psi[a, r]
        rho[a] = acc
        pi = st[3 * N + a] * s[a] + st[3 * N + m + a] * st[3 * N + 2 * m + a]
        F[a] = Fh[a] - dm[a] - rho[a] - pi
        terms[0, a], terms[1, a], terms[2, a] = rho[a], pi, dm[a]
    for a in range(m):
        for r in range(M):
            k = a * M + r
            eta, c, zeta = st[k], st[N + k], st[2 * N + k]
            d = s[a] - c
            common = (eta - rho[a]) * psi[a, r]
            rate[k] = delta[a] * s[a] * psi[a, r]
            rate[N + k] = delta_c[a] * s[a] * common * 2.0 * d / zeta ** 2
            rate[2 * N + k] = delta_w[a] * s[a] * common * 2.0 * d * d / zeta ** 3
        rate[3 * N + a] = gamma_p[a] * s[a] * s[a]
        rate[3 * N + m + a] = gamma_i[a] * s[a] * st[3 * N + 2 * m + a]
        rate[3 * N + 2 * m + a] = s[a]
    for k in range(3 * N + 3 * m):
        st[k] = st[k] + dt * rate[k]
    for k in range(2 * N, 3 * N):
        st[k] = st[k] if st[k] >= zeta_min or st[k] != st[k] else zeta_min
    for k in range(3 * N, 3 * N + 2 * m):
        st[k] = st[k] if st[k] >= 0.0 or st[k] != st[k] else 0.0
