"""A run's metrics row accumulated as the compiled engine runs, chunk by chunk, no series kept.

``metrics.summary`` computes a row from a run's whole series; a sweep member needs only the
row, so the engine hands each chunk of x and tau to ``BatchRows`` (``engine.run_members``'s
``on_chunk``) and keeps nothing else. Every number equals ``metrics.summary``'s to the last
bit: maxima are order-free; the chattering index's total variation is numpy's sum along the
time axis, which adds the steps one after another (the running sum does the same); the RMS's
mean is numpy's pairwise sum of a 1-D array, whose tree depends only on the window's length,
so ``PairwiseSum`` builds that tree up front and adds the blocks as they arrive.

The window "after the transient" (``metrics.after``) is the second half of the steps a run
kept: known in advance for a run that ends ok, only at its end for one that fails. A member
that fails is therefore run once more (``afsmc.sim.batch``), its window now known.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from afsmc import metrics

__all__ = ["BatchRows", "PairwiseSum", "WindowRows", "window_start"]

#: numpy's pairwise summation: blocks of at most this many values are summed directly
_BLOCK = 128


def _axis_names(m: int) -> tuple[str, ...]:
    names = getattr(metrics, "axis_names", None)  # a pointed axis (m = 5) names its own
    return tuple(names(m)) if names else metrics.POSE_AXES[:m]


def window_start(t: np.ndarray, kept: int) -> int:
    """The first step after the transient of a run that kept ``kept`` steps of ``t``."""
    return int(np.argmax(metrics.after(t[:kept]))) if kept else 0


def _plan(lo: int, n: int) -> Iterator[tuple[int, int] | None]:
    """numpy's pairwise tree of n values from ``lo``, in postfix order: (lo, n) a block summed
    directly, None the sum of the two values before it."""
    if n <= _BLOCK:
        yield (lo, n)
        return
    half = n // 2
    half -= half % 8
    yield from _plan(lo, half)
    yield from _plan(lo + half, n - half)
    yield None


class PairwiseSum:
    """``np.add.reduce`` of ``length`` values per column, fed in order as (rows, columns)
    blocks of any size: the same bits as the reduction of each column's whole 1-D series."""

    def __init__(self, length: int, width: int) -> None:
        self._ops = list(_plan(0, length))
        self._i = 0
        self._stack: list[np.ndarray] = []
        self._buf = np.zeros((0, width))
        self._pos = 0  # the series index of _buf's first row

    def add(self, rows: np.ndarray) -> None:
        self._buf = np.concatenate([self._buf, rows]) if len(self._buf) else rows
        ops = self._ops
        while self._i < len(ops):
            op = ops[self._i]
            if op is None:
                right = self._stack.pop()
                self._stack.append(self._stack.pop() + right)
            else:
                lo, n = op
                if lo + n > self._pos + len(self._buf):
                    break
                block = self._buf[lo - self._pos:lo - self._pos + n]
                self._stack.append(np.add.reduce(np.ascontiguousarray(block.T), axis=1))
            self._i += 1
        nxt = next((op[0] for op in ops[self._i:] if op is not None), self._pos + len(self._buf))
        self._buf, self._pos = self._buf[nxt - self._pos:].copy(), nxt

    def total(self) -> np.ndarray:
        if self._i != len(self._ops):
            raise RuntimeError("PairwiseSum: fewer values than its length")
        return self._stack[0]


class WindowRows:
    """The rows of the members ``cols`` of a batch that all keep steps 0 .. end-1 and whose
    window after the transient starts at ``start``; ``x_des``: each member's reference, (N, >=
    m) with x_des in its first m columns."""

    def __init__(self, cols: Sequence[int], x_des: Sequence[np.ndarray], *, m: int, nj: int,
                 start: int, end: int) -> None:
        self.cols, self.x_des = list(cols), list(x_des)
        self.m, self.nj, self.start, self.end = m, nj, start, end
        g = len(self.cols)
        self.p = min(m, 3)  # the tool point's axes (a pose's orientation apart)
        self.tau_all, self.tau_late = np.full((g, nj), -np.inf), np.full((g, nj), -np.inf)
        self.e_late = np.full((g, m), -np.inf)
        self.e_max, self.o_max = np.full(g, -np.inf), np.full(g, -np.inf)
        self.tv = np.zeros(g * nj)
        self.last: np.ndarray | None = None  # the window's last torque so far (g, nj)
        self.sq = PairwiseSum(end - start, g)

    def add(self, k0: int, k1: int, light: np.ndarray) -> None:
        """Steps k0 .. k1-1 (``light[k - k0, b]``: x then tau of member b)."""
        hi = min(k1, self.end)
        if hi <= k0:
            return
        m = self.m
        rows = light[:hi - k0][:, self.cols]
        x, tau = rows[..., :m], rows[..., m:]
        e = x - np.stack([xd[k0:hi, :m] for xd in self.x_des], axis=1)
        self.tau_all = np.maximum(self.tau_all, np.abs(tau).max(axis=0))
        s = max(k0, self.start) - k0
        if s >= len(e):
            return
        el, tl = e[s:], tau[s:]
        self.e_late = np.maximum(self.e_late, np.abs(el).max(axis=0))
        self.tau_late = np.maximum(self.tau_late, np.abs(tl).max(axis=0))
        q = np.sum(el[..., :self.p] ** 2, axis=2)
        self.sq.add(q)
        self.e_max = np.maximum(self.e_max, np.sqrt(q).max(axis=0))
        if m > 3:  # a pose's (or a pointed axis's) orientation error
            self.o_max = np.maximum(self.o_max,
                                    np.sqrt(np.sum(el[..., 3:] ** 2, axis=2)).max(axis=0))
        seq = tl if self.last is None else np.concatenate([self.last[None], tl])
        d = np.abs(np.diff(seq, axis=0)).reshape(len(seq) - 1, self.tv.size)
        if len(d):  # numpy's sum along time: one step after another
            self.tv = np.add.reduce(np.concatenate([self.tv[None], d]), axis=0)
        self.last = tl[-1].copy()

    def rows(self) -> list[dict[str, float]]:
        """One row per member, the keys and numbers of ``metrics.summary`` that a sweep's row
        takes (every axis and joint, max_e)."""
        w = self.end - self.start
        rms = np.sqrt(self.sq.total() / w)
        tv = self.tv.reshape(len(self.cols), self.nj)
        chat = tv / (w - 1) if w >= 2 else np.zeros_like(tv)
        out = []
        for g in range(len(self.cols)):
            row = {f"max_abs_e_{_axis_names(self.m)[i]}": float(self.e_late[g, i])
                   for i in range(self.m)}
            row.update(rms_e=float(rms[g]), max_e=float(self.e_max[g]),
                       max_abs_tau=float(self.tau_all[g].max()))
            if self.m > 3:
                row["max_e_o"] = float(self.o_max[g])
            for j in range(self.nj):
                row[f"max_abs_tau_{j + 1}"] = float(self.tau_all[g, j])
                row[f"max_abs_tau_{j + 1}_late"] = float(self.tau_late[g, j])
                row[f"chattering_{j + 1}"] = float(chat[g, j])
            out.append(row)
        return out


class BatchRows:
    """The engine's ``on_chunk`` for a batch: its members grouped by window (start, end), one
    ``WindowRows`` per group; ``row(b)`` member b's row once the run is over."""

    def __init__(self, windows: Sequence[tuple[int, int]], x_des: Sequence[np.ndarray], *,
                 m: int, nj: int) -> None:
        by: dict[tuple[int, int], list[int]] = {}
        for b, w in enumerate(windows):
            by.setdefault(w, []).append(b)
        self.groups = [WindowRows(cols, [x_des[b] for b in cols], m=m, nj=nj, start=w[0],
                                  end=w[1]) for w, cols in by.items()]
        self._where = {b: (gi, i) for gi, grp in enumerate(self.groups)
                       for i, b in enumerate(grp.cols)}
        self._rows: list[list[dict[str, float]]] | None = None

    def __call__(self, k0: int, k1: int, light: np.ndarray, status: np.ndarray,
                 kept: np.ndarray) -> None:
        for grp in self.groups:
            grp.add(k0, k1, light)

    def row(self, b: int) -> dict[str, float]:
        if self._rows is None:
            self._rows = [grp.rows() for grp in self.groups]
        gi, i = self._where[b]
        return self._rows[gi][i]
