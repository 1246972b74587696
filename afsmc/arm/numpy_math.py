"""numpy's arithmetic on plain floats, for the compiled kernels: what makes a kernel step equal
the readable law's to the last bit where the hardware allows.

- a 2x2 matrix times a vector goes through BLAS ``dgemv``, which rounds ``M[i,0] x0 +
  M[i,1] x1`` as ``fma(M[i,0], x0, M[i,1] x1)`` on FMA hardware (``fma``, ``mv``, ``tmv``; for
  m != 2 the products are loops, equal to numpy's to rounding);
- a sum over an axis is numpy's pairwise sum (``pairwise_sum``: sequential below 8 terms,
  8 lanes up to ``MAX_RULES``);
- ``sign`` is ``np.sign`` on a float (0, -0 and nan pass through).
Where the hardware rounds differently, or numpy's ``exp`` differs from libm's in the last bit,
the two differ by rounding (~1e-15 relative), which the tests bound.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["MAX_RULES", "basis", "dot", "fma", "mv", "mvf", "pairwise_sum", "sign", "tmv"]

MAX_RULES = 128  # numpy's pairwise sum is reproduced for up to 128 terms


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
def fma(a, b, c):
    """a b + c rounded once (BLAS dgemv's rounding of a 2x2 product)."""
    return _fma_intrinsic(a, b, c)


@nb.njit(cache=True, inline="always")
def mv(A, x, out):
    """out = A x for a 2-D A (m x c), as numpy's ``A @ x``."""
    if A.shape[0] == 2 and A.shape[1] == 2:
        out[0] = fma(A[0, 0], x[0], A[0, 1] * x[1])
        out[1] = fma(A[1, 0], x[0], A[1, 1] * x[1])
        return
    for i in range(A.shape[0]):
        v = 0.0
        for j in range(A.shape[1]):
            v += A[i, j] * x[j]
        out[i] = v


@nb.njit(cache=True, inline="always")
def mvf(A, x, out, m):
    """out = A x for a flat row-major m x m matrix A, as numpy's ``A @ x``."""
    if m == 2:
        out[0] = fma(A[0], x[0], A[1] * x[1])
        out[1] = fma(A[2], x[0], A[3] * x[1])
        return
    for i in range(m):
        v = 0.0
        for j in range(m):
            v += A[i * m + j] * x[j]
        out[i] = v


@nb.njit(cache=True, inline="always")
def tmv(A, x, out):
    """out = A^T x for a 2-D A (m x n), as numpy's ``A.T @ x`` (dgemv "T" at m = 2)."""
    m = A.shape[0]
    for j in range(A.shape[1]):
        if m == 2:
            out[j] = fma(A[1, j], x[1], A[0, j] * x[0])
        else:
            v = 0.0
            for i in range(m):
                v += A[i, j] * x[i]
            out[j] = v


@nb.njit(cache=True, inline="always")
def pairwise_sum(a, n):
    """numpy's add.reduce of a[0:n] (pairwise: sequential below 8 terms, 8 lanes up to 128;
    the lanes are scalars: an array here would be allocated at every call)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
    i = 8
    while i < n - (n % 8):
        r0, r1, r2, r3 = r0 + a[i], r1 + a[i + 1], r2 + a[i + 2], r3 + a[i + 3]
        r4, r5, r6, r7 = r4 + a[i + 4], r5 + a[i + 5], r6 + a[i + 6], r7 + a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


@nb.njit(cache=True, inline="always")
def sign(v):
    """np.sign on a float."""
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return v  # 0.0, -0.0 or nan, as np.sign


@nb.njit(cache=True, inline="always")
def basis(s, cen, co, wid, wo, m, psi, row, tmp):
    """Eq. (60) on one axis, as fuzzy.normalized_basis: psi[row, 0:m] = mu / sum mu, the
    centres and widths at cen[co:co + m], wid[wo:wo + m] (offsets and indices, not views:
    a view costs a reference count); ``tmp`` (>= m) scratch."""
    for j in range(m):
        z = (s - cen[co + j]) / wid[wo + j]
        tmp[j] = math.exp(-z * z)
    tot = pairwise_sum(tmp, m)
    if tot > 1e-300:
        for j in range(m):
            psi[row, j] = tmp[j] / tot
    else:  # every Gaussian underflowed: the nearest rule takes the whole weight
        best, jb = np.inf, 0
        for j in range(m):
            dj = abs(s - cen[co + j])
            if dj < best:
                best, jb = dj, j
        for j in range(m):
            psi[row, j] = 0.0
        psi[row, jb] = 1.0


@nb.njit(cache=True, inline="always")
def dot(a, ao, b, row, m, tmp):
    """numpy's (a[ao:ao + m] * b[row, :m]).sum(); ``tmp`` (>= m) scratch."""
    for j in range(m):
        tmp[j] = a[ao + j] * b[row, j]
    return pairwise_sum(tmp, m)
