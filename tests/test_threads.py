"""A batch on every core: its members in blocks on threads give the numbers of one block, a
failing member still stops alone, and a Ctrl-C (the interrupt event) ends every block."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from afsmc.scenario.build import build
from afsmc.sim.batch import batch_rows, simulate_batch
from afsmc.sim.threads import blocks_of, run_threaded

from .helpers import shipped
from .test_engine_batch import _scenarios


@pytest.mark.parametrize("count, threads, smallest", [(10, 2, 1), (7, 3, 1), (3, 8, 1),
                                                       (9, 2, 4), (5, 2, 4), (1, 4, 4)])
def test_blocks_cover_every_member_once_in_order_and_nearly_equal(count, threads, smallest):
    blocks = blocks_of(count, threads, smallest=smallest)
    assert [b for block in blocks for b in block] == list(range(count))
    assert len(blocks) <= threads and max(map(len, blocks)) - min(map(len, blocks)) <= 1
    assert len(blocks) == 1 or min(map(len, blocks)) >= smallest


def _kwargs(relative, count, duration):
    return [build(shipped(relative, duration=duration,
                          **{"nominal.mass_scale": 0.8 + 0.05 * i})).simulate_kwargs()
            for i in range(count)]


@pytest.mark.parametrize("relative, count", [("arms/puma_circle.yaml", 8),
                                             ("arms/ur5e_pointing.yaml", 8)])
def test_members_on_two_threads_compute_what_one_block_computes(relative, count):
    one = simulate_batch(_kwargs(relative, count, 0.3), threads=1)
    two = simulate_batch(_kwargs(relative, count, 0.3), threads=2)
    for a, b in zip(one, two, strict=True):
        assert (a.status, a.steps) == (b.status, b.steps) == ("ok", a.steps)
        for key in a.series:
            assert np.array_equal(a.series[key], b.series[key]), key


def test_the_paper_arms_batch_on_two_threads_keeps_each_members_outcome():
    scns = _scenarios()
    one = simulate_batch([build(s).simulate_kwargs() for s in scns], threads=1)
    two = simulate_batch([build(s).simulate_kwargs() for s in scns], threads=2)
    assert [r.status for r in two] == [r.status for r in one]
    assert "failed" in [r.status for r in two]  # a failing member stopped alone
    for a, b in zip(one, two, strict=True):
        assert a.message == b.message and np.array_equal(a.tau, b.tau)


def test_rows_without_series_on_two_threads_are_the_rows_of_one():
    scns = _scenarios()
    one = batch_rows([build(s).simulate_kwargs() for s in scns], threads=1)
    two = batch_rows([build(s).simulate_kwargs() for s in scns], threads=2)
    assert [row for _, row in two] == [row for _, row in one]


def test_an_interrupt_ends_every_block_after_its_chunk():
    from afsmc.sim.batch import _members
    from afsmc.sim.engine import run_members
    from afsmc.sim.members import MemberModels

    runs = _kwargs("arms/puma_circle.yaml", 2, 3.0)  # 6001 steps: more than one chunk
    n = round(runs[0]["duration"] / runs[0]["dt"]) + 1
    members = _members(runs)

    def job(b):
        def go(interrupt: threading.Event):
            interrupt.set()  # as the main thread does on a Ctrl-C
            models = MemberModels.batch([runs[b]["plant"]], [runs[b]["controller"].nominal])
            return run_members(models, [members[b]], dt=runs[0]["dt"], n=n, full=False,
                               interrupt=interrupt)
        return go

    results = [r for part in run_threaded([job(0), job(1)]) for r in part]
    assert [r.status for r in results] == ["interrupted", "interrupted"]
    assert all(r.steps < n for r in results)
