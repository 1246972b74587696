"""A batch on every core of one process: blocks of members on threads.

The compiled loop (``afsmc.sim.compiled_loop.step_members``) is numba code compiled with
``nogil=True`` that calls MuJoCo's C API directly: while it steps a chunk it holds no GIL, so
threads stepping blocks of members, each block its own MjModel/MjData pair
(``afsmc.sim.members.MemberModels``), run side by side on the cores. A member's arithmetic
does not depend on the members beside it (``tests/test_engine_batch.py`` holds a batch member
equal to its run alone, bit for bit), so any split into blocks gives the same numbers.

Python runs between chunks (events, the rows' accumulators, progress); a Ctrl-C reaches the
main thread only, which sets an event each block's ``run_members`` looks at after its chunk.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["THREADS_ENV", "blocks_of", "default_threads", "run_threaded"]

#: the environment variable that sets a process's threads (a local cluster's workers: their
#: share of the cores)
THREADS_ENV = "AFSMC_THREADS"

T = TypeVar("T")


def default_threads() -> int:
    """The cores this process may run on (``THREADS_ENV`` overrides; at least 1)."""
    env = os.environ.get(THREADS_ENV)
    if env:
        return max(1, int(env))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def blocks_of(count: int, threads: int, *, smallest: int = 1) -> list[list[int]]:
    """``count`` members in at most ``threads`` contiguous blocks of nearly equal size, none
    smaller than ``smallest`` (a block's fixed cost: its models), in order."""
    k = max(1, min(threads, count // max(1, smallest), count))
    size, extra = divmod(count, k)
    out, start = [], 0
    for i in range(k):
        end = start + size + (1 if i < extra else 0)
        out.append(list(range(start, end)))
        start = end
    return out


def run_threaded(jobs: Sequence[Callable[[threading.Event], T]]) -> list[T]:
    """Each job on its own thread, its results in order; the job is given the event a Ctrl-C
    sets (its ``run_members(interrupt=...)``). One job runs on the calling thread."""
    interrupt = threading.Event()
    if len(jobs) == 1:
        return [jobs[0](interrupt)]
    with ThreadPoolExecutor(max_workers=len(jobs), thread_name_prefix="afsmc-block") as pool:
        futures = [pool.submit(job, interrupt) for job in jobs]
        try:
            return [f.result() for f in futures]
        except KeyboardInterrupt:
            interrupt.set()  # each block ends after its chunk; their results say interrupted
            return [f.result() for f in futures]
