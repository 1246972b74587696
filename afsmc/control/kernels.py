"""The built-in laws as numba kernels: what the compiled engines run, in m task axes, on any arm.

Each law's equations are written once, readably, in its numpy class (``smc``, ``fsmc``,
``adaptive_fuzzy``, ``shahnazi``, ``classic``); this module repeats them per task axis, in the
numpy code's order of operations and with numpy's arithmetic (``afsmc.control.numpy_math``),
so that a kernel step equals ``law.step`` to the last bits on the paper's arm and to rounding
on an arm whose m x m products numpy gives to BLAS (tests/test_engine_kernels.py and
tests/test_arm_engine.py hold them equal, at states that reach every branch).

``pack(law)`` turns a built-in law into (law code, parameter vector ``par``, state copy); the
adaptive state is the law's own flat ``state`` array, same layout, same labels. ``law_step``
is one control step on the nominal task model that the engine formed (J_hat, M_x_hat, H_x_hat,
and for n > m the null-space terms): it writes F, tau, s, the law's terms and the posture term
and advances the state in place.

``par`` layout: ``HEADER`` = [m, n, dt, kp, kd, rcond, M (rules per axis, or 0)], then one
offset per gain name of ``GAINS`` (-1 where the law has no such gain), then lambda (m), the
posture (n), then the law's gains (``LAW_GAINS``). A kernel reads a gain by its name,
``par[_at(par, K_):]``, never by a position that another law's layout would shift.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from afsmc.arm.numpy_math import MAX_RULES, basis, dot, fma, mv, sign, tmv
from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80
from afsmc.control.base import TaskSpaceController
from afsmc.control.classic import OSC, ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

__all__ = ["CODES", "GAINS", "HEADER", "LAW_GAINS", "MAX_RULES", "law_step", "pack",
           "posture_vector", "supports"]

SMC19_, SMC36_, BOUNDARY_, FSMC_, AFSMC61_, AFSMC80_, SHAHNAZI_, CT_, STA_, OSC_ = range(10)
#: the law code of each built-in law class (exact class: a subclass may change the law)
CODES: dict[type[TaskSpaceController], int] = {
    SMC19: SMC19_, SMC36: SMC36_, SMCBoundary: BOUNDARY_, FSMC: FSMC_, AFSMC61: AFSMC61_,
    AFSMC80: AFSMC80_, Shahnazi: SHAHNAZI_, ComputedTorque: CT_, SuperTwisting: STA_, OSC: OSC_}
#: every gain a kernel reads, by the name of the law's attribute that holds it
GAINS = ("K", "beta", "phi", "half_width", "delta", "Gamma", "gamma_tanh", "gamma_width",
         "centres", "widths", "Kp", "Kd", "k1", "k2", "delta_c", "delta_w", "gamma_p",
         "gamma_i", "zeta_min")
(K_, BETA_, PHI_, HALF_WIDTH_, DELTA_, GAMMA_, GAMMA_TANH_, GAMMA_WIDTH_, CENTRES_, WIDTHS_,
 KP_, KD_, K1_, K2_, DELTA_C_, DELTA_W_, GAMMA_P_, GAMMA_I_, ZETA_MIN_) = range(len(GAINS))
#: the gains each law's kernel reads
LAW_GAINS: dict[int, tuple[str, ...]] = {
    SMC19_: ("K",), SMC36_: ("K", "beta"), BOUNDARY_: ("K", "beta", "phi"),
    FSMC_: ("K", "beta", "half_width"), AFSMC61_: ("beta", "delta", "centres", "widths"),
    AFSMC80_: ("beta", "delta", "Gamma", "gamma_tanh", "gamma_width", "centres", "widths"),
    SHAHNAZI_: ("beta", "delta", "delta_c", "delta_w", "gamma_p", "gamma_i", "zeta_min"),
    CT_: ("Kp", "Kd"), STA_: ("beta", "k1", "k2"), OSC_: ("Kp", "Kd")}
HEADER = 7
LAM = HEADER + len(GAINS)  # lambda starts here
PATCHABLE = ("step", "force", "rate", "model", "sliding", "nullspace", "switching", "rho",
             "robust")


def supports(law: TaskSpaceController) -> bool:
    """Has this law a kernel (a built-in law, no method replaced on the object, a rule base
    the kernels' scratch holds)?"""
    if type(law) not in CODES or any(name in vars(law) for name in PATCHABLE):
        return False  # another class, or a method replaced on this object: not the kernel's law
    rules: Any = getattr(law, "rules", None) or getattr(law, "M", 0)
    return (rules if isinstance(rules, int) else rules.size) <= MAX_RULES


def _gain(law: Any, name: str) -> list[float]:
    """A gain of a law by its kernel name, flat (a matrix row-major, a rule base per axis)."""
    if name in ("centres", "widths"):
        return list(np.ravel(getattr(law.rules, name)))
    if name == "gamma_tanh":
        return [1.0 if law.gamma_mode == "tanh" else 0.0]
    return list(np.ravel(getattr(law, name)))


def pack(law: TaskSpaceController) -> tuple[int, np.ndarray, np.ndarray]:
    """(law code, par, state copy) of a built-in law; KeyError for any other."""
    code = CODES[type(law)]
    c: Any = law
    M = c.M if code == SHAHNAZI_ else c.rules.size if code in (AFSMC61_, AFSMC80_) else 0
    offsets = [-1.0] * len(GAINS)
    gains: list[float] = []
    start = LAM + c.m + c.n
    for name in LAW_GAINS[code]:
        offsets[GAINS.index(name)] = float(start + len(gains))
        gains += _gain(c, name)
    head = [c.m, c.n, c.dt, c.kp, c.kd, c.rcond, M, *offsets, *c.lam, *c.posture]
    return code, np.array(head + gains, dtype=float), np.array(c.state, dtype=float)


@nb.njit(cache=True, inline="always")
def _at(par, slot):
    """Where the gain ``slot`` (an index of GAINS) starts in ``par``."""
    return int(par[HEADER + slot])


@nb.njit(cache=True, inline="always")
def _mx_row(A, V, i, W, j, m):
    """W[j] = A @ V[i] for a 2-D A (m, m) and rows of V, W (numpy's rounding at m = 2). Rows
    by index, not views: a view costs a reference count, which this hot path cannot afford."""
    if m == 2:
        v0, v1 = V[i, 0], V[i, 1]
        W[j, 0] = fma(A[0, 0], v0, A[0, 1] * v1)
        W[j, 1] = fma(A[1, 0], v0, A[1, 1] * v1)
        return
    for r in range(m):
        acc = 0.0
        for c in range(m):
            acc += A[r, c] * V[i, c]
        W[j, r] = acc


@nb.njit(cache=True, inline="always")
def _gain_s(par, o, s, W, j, m):
    """W[j] = beta @ s for beta flat row-major at par[o:] (numpy's rounding at m = 2)."""
    if m == 2:
        W[j, 0] = fma(par[o], s[0], par[o + 1] * s[1])
        W[j, 1] = fma(par[o + 2], s[0], par[o + 3] * s[1])
        return
    for r in range(m):
        acc = 0.0
        for c in range(m):
            acc += par[o + r * m + c] * s[c]
        W[j, r] = acc


@nb.njit(cache=True)
def law_step(code, par, st, q, qd, x, xd, ref, J, Mx, Hx, NT, Mv, h, F, tau, s, terms, null,
             lv, psi, rate):
    """One step of law ``code`` (``law.step``): F (m), tau (n), s (m), terms (3, m) and the
    posture term ``null`` (n), written in place; the state ``st`` advances (after F used the
    old state). ``ref`` (3 m): x_d, xd_d, xdd_d. ``J`` (m, n), ``Mx`` (m, m), ``Hx`` (m): the
    nominal task model; for n > m
    also ``NT`` (n, n), ``Mv`` = M_hat (kp (posture - q) - kd qd) (n,) and ``h`` = h_hat (n,),
    used as scratch (overwritten). Scratch: ``lv`` (6, m): rows e, edot, xdd_r, F_hat, beta s
    and one more; ``psi`` (m, >= M) and ``rate`` (the state's size). Only the rows of ``terms``
    that the law names are written."""
    m, n, dt, M = int(par[0]), int(par[1]), par[2], int(par[6])
    E, ED, XR, FH, DM = 0, 1, 2, 3, 4  # rows of lv
    # base.sliding, eq. (14)-(17), (20)
    for a in range(m):
        lam = par[LAM + a]
        e, ed = x[a] - ref[a], xd[a] - ref[m + a]
        lv[E, a], lv[ED, a] = e, ed
        s[a] = ed + lam * e
        lv[XR, a] = ref[2 * m + a] - lam * ed
    _mx_row(Mx, lv, XR, lv, FH, m)
    for a in range(m):
        lv[FH, a] += Hx[a]
    if code in (CT_, OSC_):  # computed torque; OSC: without xdd_d
        oKp, oKd = _at(par, KP_), _at(par, KD_)
        for a in range(m):
            terms[0, a] = -par[oKd + a] * lv[ED, a] - par[oKp + a] * lv[E, a]
            lv[XR, a] = ref[2 * m + a] + terms[0, a] if code == CT_ else terms[0, a]
        _mx_row(Mx, lv, XR, lv, DM, m)
        for a in range(m):
            F[a] = lv[DM, a] + Hx[a]
    elif code == SMC19_:  # eq. (19)
        oK = _at(par, K_)
        for a in range(m):
            terms[0, a] = par[oK + a] * sign(s[a])
            F[a] = lv[FH, a] - terms[0, a]
    elif code in (SMC36_, BOUNDARY_, FSMC_):
        oK = _at(par, K_)
        _gain_s(par, _at(par, BETA_), s, lv, DM, m)  # beta s
        for a in range(m):
            Fh, K, dm = lv[FH, a], par[oK + a], lv[DM, a]
            if code == FSMC_:  # eq. (47)-(54)
                Fp, Fn = Fh + K - dm, Fh - K - dm
                hw2 = 2.0 * par[_at(par, HALF_WIDTH_)]
                u = min(max(s[a] / hw2 + 0.5, 0.0), 1.0) if s[a] == s[a] else s[a]
                f1 = 1.0 - 2.0 * u * u if u <= 0.5 else 2.0 * (u - 1.0) * (u - 1.0)
                f2 = 1.0 - f1
                F[a] = (f1 * Fp + f2 * Fn) / (f1 + f2)
                terms[0, a], terms[1, a], terms[2, a] = Fp, Fn, f1 / (f1 + f2)
            else:
                if code == SMC36_:  # eq. (36)
                    sw = K * sign(s[a])
                else:  # boundary layer: K sat(s / phi)
                    v = s[a] / par[_at(par, PHI_) + a]
                    sw = K * (-1.0 if v < -1.0 else (1.0 if v > 1.0 else v))
                F[a] = Fh - sw - dm
                terms[0, a], terms[1, a] = sw, dm
    elif code in (AFSMC61_, AFSMC80_):  # eq. (61), (80), rate (77)
        _gain_s(par, _at(par, BETA_), s, lv, DM, m)
        oD, oC, oW = _at(par, DELTA_), _at(par, CENTRES_), _at(par, WIDTHS_)
        for a in range(m):
            basis(s[a], par, oC + a * M, par, oW + a * M, M, psi, a, rate)
            rho = dot(st, a * M, psi, a, M, rate)
            if code == AFSMC61_:  # eq. (61): no robust term
                F[a] = lv[FH, a] - rho - lv[DM, a]
                terms[0, a], terms[1, a] = rho, lv[DM, a]
            else:  # eq. (80): Gamma sgn(s) or Gamma tanh(s / width)
                G = par[_at(par, GAMMA_) + a]
                if par[_at(par, GAMMA_TANH_)] == 0.0:
                    rb = G * sign(s[a])
                else:
                    rb = G * math.tanh(s[a] / par[_at(par, GAMMA_WIDTH_)])
                F[a] = lv[FH, a] - rb - rho - lv[DM, a]
                terms[0, a], terms[1, a], terms[2, a] = rho, rb, lv[DM, a]
        for a in range(m):
            k = par[oD + a] * s[a]
            for r in range(M):
                st[a * M + r] = st[a * M + r] + dt * (k * psi[a, r])
    elif code == SHAHNAZI_:
        _shahnazi(par, st, m, M, s, lv, dt, F, terms, psi, rate)
    else:  # super-twisting
        _gain_s(par, _at(par, BETA_), s, lv, DM, m)
        o1, o2 = _at(par, K1_), _at(par, K2_)
        for a in range(m):
            tw = par[o1 + a] * math.sqrt(abs(s[a])) * sign(s[a])
            F[a] = lv[FH, a] - lv[DM, a] - tw + st[a]
            terms[0, a], terms[1, a], terms[2, a] = tw, st[a], lv[DM, a]
        for a in range(m):
            st[a] = st[a] + dt * (-par[o2 + a] * sign(s[a]))
    tmv(J, F, tau)  # J^T F
    if n == m:
        return
    for j in range(n):
        h[j] = Mv[j] + h[j]  # h is the engine's scratch copy of h_hat
    mv(NT, h, null)
    for j in range(n):
        tau[j] += null[j]


@nb.njit(cache=True)
def posture_vector(par, q, qd, out):
    """kp (posture - q) - kd qd (1/s^2 rad), the vector M_hat multiplies in the posture
    term."""
    m, n, kp, kd = int(par[0]), int(par[1]), par[3], par[4]
    posture = par[LAM + m:LAM + m + n]
    for j in range(n):
        out[j] = kp * (posture[j] - q[j]) - kd * qd[j]


@nb.njit(cache=True)
def _shahnazi(par, st, m, M, s, lv, dt, F, terms, psi, rate):
    """Shahnazi.force, .rate and the projection of .step (state [eta, c, zeta, kP, kI,
    z]); ``lv``: law_step's rows (F_hat in row 3; beta s, rho written in rows 4, 5),
    ``psi``, ``rate``: scratch."""
    FH, DM, RHO = 3, 4, 5
    _gain_s(par, _at(par, BETA_), s, lv, DM, m)
    oD, oDc, oDw = _at(par, DELTA_), _at(par, DELTA_C_), _at(par, DELTA_W_)
    oGp, oGi = _at(par, GAMMA_P_), _at(par, GAMMA_I_)
    zeta_min = par[_at(par, ZETA_MIN_)]
    N = m * M
    for a in range(m):
        basis(s[a], st, N + a * M, st, 2 * N + a * M, M, psi, a, rate)
        lv[RHO, a] = dot(st, a * M, psi, a, M, rate)
    for a in range(m):
        pi = st[3 * N + a] * s[a] + st[3 * N + m + a] * st[3 * N + 2 * m + a]
        F[a] = lv[FH, a] - lv[DM, a] - lv[RHO, a] - pi
        terms[0, a], terms[1, a], terms[2, a] = lv[RHO, a], pi, lv[DM, a]
    # rate, from the state before the update; then state += dt rate and the projection
    for a in range(m):
        for r in range(M):
            k = a * M + r
            eta, c, zeta = st[k], st[N + k], st[2 * N + k]
            d = s[a] - c
            common = (eta - lv[RHO, a]) * psi[a, r]
            rate[k] = par[oD + a] * s[a] * psi[a, r]
            rate[N + k] = par[oDc + a] * s[a] * common * 2.0 * d / (zeta * zeta)
            rate[2 * N + k] = par[oDw + a] * s[a] * common * 2.0 * d * d / math.pow(zeta, 3.0)
        rate[3 * N + a] = par[oGp + a] * s[a] * s[a]
        rate[3 * N + m + a] = par[oGi + a] * s[a] * st[3 * N + 2 * m + a]
        rate[3 * N + 2 * m + a] = s[a]
    for k in range(3 * N + 3 * m):
        st[k] = st[k] + dt * rate[k]
    for k in range(2 * N, 3 * N):
        st[k] = st[k] if st[k] >= zeta_min or st[k] != st[k] else zeta_min
    for k in range(3 * N, 3 * N + 2 * m):
        st[k] = st[k] if st[k] >= 0.0 or st[k] != st[k] else 0.0
