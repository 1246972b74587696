"""Many runs of one arm stepped together: B copies in one MjModel, one compiled loop.

Each member is its own copy of the arm (``plant.side_by_side``: its own true parameters and
payload), attached side by side in one model (``afsmc.sim.members``), so a member's numbers
are the numbers of the same arm alone (tests/test_engine_batch.py holds q, qd, tau equal to the
single run's, bit for bit). ``simulate_batch`` takes the arguments of ``simulate.simulate`` for
each member; the members share the arm, the time step, the number of steps, the substeps and
gravity (``batch_key`` says which runs can share a batch).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import numpy as np

from afsmc.sim.outcome import LATE_INTERRUPT
from afsmc.sim.result import RunResult
from afsmc.sim.simulate import engine_support, member

__all__ = ["BatchReset", "batch_key", "batch_rows", "simulate_batch"]


def batch_key(run: Mapping[str, Any]) -> tuple | None:
    """Runs with the same key can share a batch; None: this run goes alone."""
    if engine_support(**run) is not None:
        return None
    plant, nominal = run["plant"], run["controller"].nominal
    if plant.batchable() is not None:
        return None
    has_nominal = hasattr(nominal, "model")
    if has_nominal and getattr(nominal, "spec", None) is None:
        return None  # a MuJoCo nominal model with no spec to copy
    return (plant.batch_signature(), round(run["duration"] / run["dt"]) + 1, float(run["dt"]),
            int(run.get("substeps", 1)), int(nominal.model.nbody) if has_nominal else 0)


def simulate_batch(runs: Sequence[Mapping[str, Any]], *, full: bool = True,
                   progress=None, threads: int = 1) -> list[RunResult]:
    """Run B simulate() argument sets together; results in order, each as ``simulate`` gives
    it (``full=False``: only x, x_des, e and tau are recorded, for metrics). ``threads``: the
    members in that many blocks stepped side by side (``afsmc.sim.threads``)."""
    simulate_batch_check(runs)
    r0 = runs[0]
    n = round(r0["duration"] / r0["dt"]) + 1
    return _run_batch(runs, _members(runs), n=n, full=full, progress=progress,
                      threads=threads)


#: members per block at the least: a block's fixed cost is its own MuJoCo models
MIN_BLOCK = 4


def _run_batch(runs: Sequence[Mapping[str, Any]], members: list, *, n: int, full: bool,
               progress=None, rows=None, threads: int = 1) -> list[RunResult]:
    """The members in blocks (one block: ``threads`` 1), each its own models, on threads;
    ``rows(block)``: the rows' accumulator of a block's members (``afsmc.sim.batch_metrics``),
    handed each chunk of theirs."""
    from afsmc.sim.engine import run_members
    from afsmc.sim.members import MemberModels
    from afsmc.sim.threads import blocks_of, run_threaded

    blocks = blocks_of(len(runs), threads, smallest=MIN_BLOCK)

    def job(i: int, block: list[int]):
        def go(interrupt):
            models = MemberModels.batch([runs[b]["plant"] for b in block],
                                        [runs[b]["controller"].nominal for b in block])
            results = run_members(models, [members[b] for b in block], dt=runs[0]["dt"], n=n,
                                  full=full, progress=progress if i == 0 else None,
                                  info={"batch_size": len(runs)}, interrupt=interrupt,
                                  on_chunk=None if rows is None else rows(block))
            if any(_bad_state_warnings(models.true_data)):  # counted since the reset
                # MuJoCo reset the block's state on one member's bad value: run each alone
                raise BatchReset("MuJoCo reset the batch (bad qpos/qvel/qacc)")
            return results
        return go

    results = [r for part in run_threaded([job(i, blk) for i, blk in enumerate(blocks)])
               for r in part]
    for r, res in zip(runs, results, strict=True):
        res.info.update(r["plant"].run_info("compiled"))
    return results


def batch_rows(runs: Sequence[Mapping[str, Any]], *, progress=None, threads: int = 1
               ) -> list[tuple[RunResult, dict[str, float]]]:
    """``simulate_batch`` keeping no series: each run's result (its outcome, no series) and
    its metrics row, the keys and numbers ``metrics.summary`` gives of its whole series
    (``afsmc.sim.batch_metrics``), {} for a run that kept no step or was interrupted. A member
    that fails is run again with the others that failed, its window after the transient now
    known (at most twice the cost of a failed run; a run that ends ok runs once)."""
    from afsmc.sim.batch_metrics import BatchRows, window_start

    simulate_batch_check(runs)
    r0 = runs[0]
    n = round(r0["duration"] / r0["dt"]) + 1
    t = np.arange(n) * r0["dt"]  # the engine's own t
    members = _members(runs)
    m, nj = members[0].law.m, len(members[0].q0)
    acc = _BlockRows(lambda block: BatchRows([(window_start(t, n), n)] * len(block),
                                             [members[b].x_ref for b in block], m=m, nj=nj))
    results = _run_batch(runs, members, n=n, full=False, progress=progress, rows=acc,
                         threads=threads)
    if any(r.status == "interrupted" or r.info.get(LATE_INTERRUPT) for r in results):
        return [(r, {}) for r in results]  # a Ctrl-C, perhaps as a chunk was being taken
    rows = [acc.row(b) if res.status == "ok" else {} for b, res in enumerate(results)]
    again = [b for b, res in enumerate(results) if res.status == "failed" and res.steps]
    if again:
        kept = [results[b].steps for b in again]
        acc = _BlockRows(lambda block: BatchRows(
            [(window_start(t, kept[i]), kept[i]) for i in block],
            [members[again[i]].x_ref for i in block], m=m, nj=nj))
        redo = _run_batch([runs[b] for b in again], [members[b] for b in again], n=n,
                          full=False, rows=acc, threads=threads)
        for i, (b, res) in enumerate(zip(again, redo, strict=True)):
            if (res.status, res.steps) != ("failed", kept[i]):
                raise RuntimeError(f"run {b} of the batch did not repeat its failure")
            rows[b] = acc.row(i)
    return list(zip(results, rows, strict=True))


def simulate_batch_check(runs: Sequence[Mapping[str, Any]]) -> None:
    """Refuse runs that cannot share a batch (``batch_key``)."""
    keys = {batch_key(r) for r in runs}
    if None in keys or len(keys) != 1:
        raise ValueError("simulate_batch: the runs need the compiled engine and one arm, "
                         "time step, length, substeps and gravity (see batch_key)")


def _members(runs: Sequence[Mapping[str, Any]]) -> list:
    """The engine's members, built one at a time; equal inputs (a sweep's shared path, no
    disturbance) held once: a batch's inputs grow with what differs, not with its size."""
    seen: dict[tuple, np.ndarray] = {}
    out = []
    for r in runs:
        mb = member(**r)
        for attr in ("x_ref", "F_ext", "noise", "frames"):
            a = getattr(mb, attr)
            if a is None:
                continue
            a = np.ascontiguousarray(a, dtype=float)
            key = (attr, a.shape, hashlib.blake2b(a.data, digest_size=16).digest())
            setattr(mb, attr, seen.setdefault(key, a))
        out.append(mb)
    return out


class _BlockRows:
    """The rows' accumulators of a batch run in blocks: ``self(block)`` makes (and keeps) a
    block's, ``row(b)`` member b's row (b in the whole batch)."""

    def __init__(self, make) -> None:
        self.make, self.where = make, {}

    def __call__(self, block: list[int]):
        acc = self.make(block)
        self.where.update({b: (acc, i) for i, b in enumerate(block)})
        return acc

    def row(self, b: int) -> dict[str, float]:
        acc, i = self.where[b]
        return acc.row(i)


class BatchReset(RuntimeError):
    """MuJoCo's own checks reset the batch's mjData: the members must be run alone."""


def _bad_state_warnings(d: mujoco.MjData) -> tuple[int, ...]:
    W = mujoco.mjtWarning
    return tuple(int(d.warning[w].number) for w in (W.mjWARN_BADQPOS, W.mjWARN_BADQVEL,
                                                    W.mjWARN_BADQACC))

