"""The task-space model of any arm on plain arrays, for compiled loops (numba kernels).

``task_space`` is ``afsmc.arm.task_model.NominalArm.at``'s algebra after MuJoCo has given J,
dJ/dt, M^-1 J^T and M^-1 h: M_x = (J M^-1 J^T)^-1 (a pseudo-inverse dropping the eigenvalues at
or below ``rcond`` x the largest, as numpy's ``pinv`` of the symmetric matrix), H_x, Jbar and
N^T. At m <= 3 task axes a LAPACK call costs more than the algebra, so the small symmetric
eigenproblems are solved in closed form (``_sym_eigvals``) or by Jacobi rotations
(``_sym_eig``, ``_sigma_min``), the inverse by Cholesky; tests/test_arm_engine.py holds the
results to numpy's (M_x to 1e-13 relative, sigma_min to 1e-11 of the largest singular value).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["matvec", "mv", "task_space", "tmatvec"]


@nb.njit(cache=True)
def _sym_eig(A, m, w, V, S):
    """Eigenvalues ``w`` (m,) and eigenvectors (columns of ``V``) of a symmetric m x m matrix,
    by cyclic Jacobi rotations (m <= 3: a few sweeps reach rounding); ``S``: scratch (m, m)."""
    for i in range(m):
        for j in range(m):
            S[i, j] = A[i, j]
    for i in range(m):
        for j in range(m):
            V[i, j] = 1.0 if i == j else 0.0
    for _ in range(50):
        off, diag = 0.0, 0.0
        for i in range(m):
            diag += S[i, i] * S[i, i]
            for j in range(i + 1, m):
                off += S[i, j] * S[i, j]
        if off <= 1e-30 * diag:  # off-diagonal at rounding (1e-15) of the diagonal: done
            break
        for p in range(m):
            for q in range(p + 1, m):
                if S[p, q] == 0.0:
                    continue
                theta = (S[q, q] - S[p, p]) / (2.0 * S[p, q])
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta
                                                                              + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                sn = t * c
                for k in range(m):  # S <- S G, then G^T S
                    skp, skq = S[k, p], S[k, q]
                    S[k, p], S[k, q] = c * skp - sn * skq, sn * skp + c * skq
                for k in range(m):
                    spk, sqk = S[p, k], S[q, k]
                    S[p, k], S[q, k] = c * spk - sn * sqk, sn * spk + c * sqk
                for k in range(m):
                    vkp, vkq = V[k, p], V[k, q]
                    V[k, p], V[k, q] = c * vkp - sn * vkq, sn * vkp + c * vkq
    for i in range(m):
        w[i] = S[i, i]


@nb.njit(cache=True)
def _sym_eigvals(A, m):
    """(smallest, largest) eigenvalue of a symmetric m x m matrix, m <= 3, in closed form
    (the trigonometric solution of the characteristic cubic; accurate to ~1e-15 of the
    largest)."""
    if m == 1:
        return A[0, 0], A[0, 0]
    if m == 2:
        mean, d = 0.5 * (A[0, 0] + A[1, 1]), 0.5 * (A[0, 0] - A[1, 1])
        r = math.hypot(d, A[0, 1])
        return mean - r, mean + r
    p1 = A[0, 1] ** 2 + A[0, 2] ** 2 + A[1, 2] ** 2
    qm = (A[0, 0] + A[1, 1] + A[2, 2]) / 3.0
    if p1 == 0.0:
        return min(A[0, 0], A[1, 1], A[2, 2]), max(A[0, 0], A[1, 1], A[2, 2])
    a, b, c = A[0, 0] - qm, A[1, 1] - qm, A[2, 2] - qm
    p = math.sqrt((a * a + b * b + c * c + 2.0 * p1) / 6.0)
    det = (a * (b * c - A[1, 2] * A[1, 2]) - A[0, 1] * (A[0, 1] * c - A[1, 2] * A[0, 2])
           + A[0, 2] * (A[0, 1] * A[1, 2] - b * A[0, 2]))
    r = min(max(det / (2.0 * p ** 3), -1.0), 1.0)
    phi = math.acos(r) / 3.0
    big = qm + 2.0 * p * math.cos(phi)
    small = qm + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return small, big


@nb.njit(cache=True)
def _spd_inverse(A, m, out, L, Li):
    """The inverse of a symmetric positive definite m x m matrix, by Cholesky (``L``, ``Li``:
    scratch (m, m))."""
    L[:, :] = 0.0
    Li[:, :] = 0.0
    for j in range(m):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, m):
            v = A[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / L[j, j]
    # L^-1, then A^-1 = L^-T L^-1
    for j in range(m):
        Li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, m):
            v = 0.0
            for k in range(j, i):
                v -= L[i, k] * Li[k, j]
            Li[i, j] = v / L[i, i]
    for i in range(m):
        for j in range(m):
            v = 0.0
            for k in range(max(i, j), m):
                v += Li[k, i] * Li[k, j]
            out[i, j] = v


@nb.njit(cache=True)
def task_space(J, Jdot, MinvJT, Minv_h, qd, rcond, Mx, Hx, Jbar, NT, ws, pose=False):
    """M_x = (J M^-1 J^T)^-1 (a pseudo-inverse dropping eigenvalues at or below ``rcond`` x
    the largest, as numpy's pinv), H_x = M_x (J M^-1 h - Jdot qd), Jbar = M^-1 J^T M_x,
    N^T = I - J^T Jbar^T, in place; returns (regularised, sigma_min of J).
    Shapes: J, Jdot (m, n), MinvJT (n, m), Minv_h, qd (n,); ``ws``: scratch (7, m, m).
    ``pose``: the rows are a point's 3 and a turn's 3 (metres and radians): the conditioning
    is judged on the diagonally scaled J M^-1 J^T, as ``NominalArm.at`` does, and sigma_min
    is the point's (its 3 rows)."""
    m, n = J.shape
    A, V, S, L, Li = ws[0], ws[1], ws[2], ws[3], ws[4]
    w, r = ws[5, 0], ws[6, 0]
    for i in range(m):
        for j in range(m):
            v = 0.0
            for k in range(n):
                v += J[i, k] * MinvJT[k, j]
            A[i, j] = v
    for i in range(m):  # symmetric in exact arithmetic: its mean, for the eigen solver
        for j in range(i + 1, m):
            A[i, j] = A[j, i] = 0.5 * (A[i, j] + A[j, i])
    if pose:  # without units: D^-1 A D^-1, D = sqrt(diag A) (r holds D; 1 on a row of J
        for i in range(m):  # that is zero, or a state gone bad: that axis left unscaled)
            r[i] = math.sqrt(A[i, i]) if A[i, i] > 0.0 else 1.0
        for i in range(m):
            for j in range(m):
                A[i, j] = A[i, j] / (r[i] * r[j])
    if m <= 3:
        small, big = _sym_eigvals(A, m)
    else:  # no closed form: the Jacobi eigenvalues
        _sym_eig(A, m, w, V, S)
        small, big = w[:m].min(), w[:m].max()
    regularised = abs(small) < rcond * abs(big) or not small > 0.0
    if regularised:  # the eigenvectors too (numpy's pinv of a symmetric matrix)
        _sym_eig(A, m, w, V, S)
        wmax = np.abs(w).max()
        for i in range(m):
            for j in range(m):
                v = 0.0
                for k in range(m):
                    if abs(w[k]) > rcond * wmax:
                        v += V[i, k] * V[j, k] / w[k]
                Mx[i, j] = v
    else:
        _spd_inverse(A, m, Mx, L, Li)
    if pose:  # back to units: M_x = D^-1 (D^-1 A D^-1)^-1 D^-1
        for i in range(m):
            for j in range(m):
                Mx[i, j] = Mx[i, j] / (r[i] * r[j])
    for i in range(m):
        v = 0.0
        for k in range(n):
            v += J[i, k] * Minv_h[k] - Jdot[i, k] * qd[k]
        r[i] = v
    for i in range(m):
        v = 0.0
        for k in range(m):
            v += Mx[i, k] * r[k]
        Hx[i] = v
    for i in range(n):
        for j in range(m):
            v = 0.0
            for k in range(m):
                v += MinvJT[i, k] * Mx[k, j]
            Jbar[i, j] = v
    for i in range(n):
        for j in range(n):
            v = 1.0 if i == j else 0.0
            for k in range(m):
                v -= J[k, i] * Jbar[j, k]
            NT[i, j] = v
    mp = 3 if pose else m  # sigma_min of J (a pose: of its point's rows) from J J^T, or by
    for i in range(mp):  # Jacobi near a singular pose
        for j in range(mp):
            v = 0.0
            for k in range(n):
                v += J[i, k] * J[j, k]
            A[i, j] = v
    small, big = _sym_eigvals(A, mp)
    if small > 1e-6 * big:
        return regularised, math.sqrt(small)
    return regularised, _sigma_min(J[:mp])


@nb.njit(cache=True)
def _sigma_min(J):
    """The smallest singular value of J (m, n), m <= n, by one-sided Jacobi on the rows (as
    accurate as an SVD near a singular pose, where the eigenvalues of J J^T lose half the
    digits)."""
    m, n = J.shape
    R = J.copy()
    for _ in range(50):
        rotated = False
        for p in range(m):
            for q in range(p + 1, m):
                a, b, c = 0.0, 0.0, 0.0
                for k in range(n):
                    a += R[p, k] * R[p, k]
                    b += R[q, k] * R[q, k]
                    c += R[p, k] * R[q, k]
                if abs(c) <= 1e-15 * math.sqrt(a * b):  # orthogonal to rounding
                    continue
                rotated = True
                zeta = (b - a) / (2.0 * c)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for k in range(n):
                    rp, rq = R[p, k], R[q, k]
                    R[p, k], R[q, k] = cs * rp - sn * rq, sn * rp + cs * rq
        if not rotated:
            break
    best = np.inf
    for p in range(m):
        v = 0.0
        for k in range(n):
            v += R[p, k] * R[p, k]
        best = min(best, math.sqrt(v))
    return best


@nb.njit(cache=True)
def matvec(A, x, out):
    """out = A x for a flat row-major r x c matrix A (r = len(out), c = len(x)), by loops
    (a BLAS call costs more than the product at these sizes)."""
    r, c = out.shape[0], x.shape[0]
    for i in range(r):
        v = 0.0
        for j in range(c):
            v += A[i * c + j] * x[j]
        out[i] = v


@nb.njit(cache=True)
def mv(A, x, out):
    """out = A x for a 2-D A."""
    for i in range(A.shape[0]):
        v = 0.0
        for j in range(A.shape[1]):
            v += A[i, j] * x[j]
        out[i] = v


@nb.njit(cache=True)
def tmatvec(A, x, out):
    """out = A^T x for a 2-D A."""
    for j in range(A.shape[1]):
        v = 0.0
        for i in range(A.shape[0]):
            v += A[i, j] * x[i]
        out[j] = v
