"""Driving a sweep's tasks: in this process, or on Dask with a bounded number in flight.

The samples are cut into tasks of ``batch`` samples (``execute.run_samples``, one compiled
batch each). On Dask at most a few tasks per worker are submitted at once, the next one as
each finishes, so neither the driver nor the scheduler holds a sweep of 10^6 runs at once
(``Samples`` builds each scenario when its task is cut). A worker lost under a task is
Dask's to retry elsewhere (``distributed.scheduler.allowed-failures``); a task that still
fails is split into its samples, each run on its own, and a sample that fails alone is a row
with the reason. Rows reach ``on_row`` as they arrive; ``keep=False``: not kept here either
(the caller writes them), so the driver's memory does not grow with the sweep.
"""

from __future__ import annotations

import itertools
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from afsmc.errors import UserError
from afsmc.sim.threads import THREADS_ENV, default_threads
from afsmc.sweep.file import Sample

__all__ = ["IN_FLIGHT_PER_WORKER", "TASK_RETRIES", "drive"]

#: tasks submitted ahead per worker: enough to keep it busy, few enough to hold little
IN_FLIGHT_PER_WORKER = 3
#: Dask's retries of a task that raised (a run never raises: this covers the worker's side)
TASK_RETRIES = 1

OnRow = Callable[[dict[str, Any], int, int], None]
Rows = list[dict[str, Any]]
#: a task: (samples, log_dir) -> their rows (``execute.run_samples``)
RunTask = Callable[..., Rows]
#: the row of a sample that produced none: (sample, status, message)
ErrorRow = Callable[[Sample, str, str], dict[str, Any]]


def _chunks(samples: Sequence[Sample], size: int) -> Iterator[list[Sample]]:
    for i in range(0, len(samples), size):
        yield list(samples[i:i + size])


def drive(samples: Sequence[Sample], *, size: int, run_task: RunTask, error_row: ErrorRow,
          warm: Callable[[], None], workers: int, scheduler: str | None = None,
          log_dir: str | None = None, on_row: OnRow | None = None, keep: bool = True
          ) -> tuple[list[dict[str, Any]], bool]:
    """Run every sample, ``size`` a task (``run_task``; ``warm`` loads the engine before a
    local cluster forks its workers); returns (rows in run-id order, or [] with
    ``keep=False``, interrupted?). ``workers=0``: serial, in this process.
    ``on_row(row, done, total)`` is called as each row arrives."""
    total = len(samples)
    if size < 1:
        raise UserError("--batch: must be >= 1")
    rows: list[dict[str, Any]] = []
    done = [0]

    def take(batch_rows: list[dict[str, Any]]) -> None:
        for row in batch_rows:
            if row["status"] == "interrupted":  # a Ctrl-C inside a run: not a finished row
                raise KeyboardInterrupt
            done[0] += 1
            if keep:
                rows.append(row)
            if on_row:
                on_row(row, done[0], total)

    interrupted = False
    if workers == 0 and scheduler is None:
        try:
            for chunk in _chunks(samples, size):
                take(run_task(chunk, log_dir))
        except KeyboardInterrupt:
            interrupted = True
    else:
        interrupted = _on_dask(_chunks(samples, size), take, run_task, error_row,
                               _client(workers, scheduler, warm), workers=workers,
                               log_dir=log_dir)
    return sorted(rows, key=lambda r: r["run_id"]), interrupted


def _client(workers: int, scheduler: str | None, warm: Callable[[], None]
            ) -> tuple[Any, Any]:
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="5s"), None
        except OSError as exc:
            raise UserError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    # workers start with SIGINT ignored (inherited across exec), so a Ctrl-C at the terminal,
    # which reaches the whole process group, stops only this driver: it cancels the tasks and
    # closes the cluster, and no worker dies printing a traceback
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    threads_before = os.environ.get(THREADS_ENV)
    try:
        # workers are forked from this process once it has loaded the compiled engine: a
        # spawned worker would import everything and load the kernels again (~2 s each)
        warm()
        with dask.config.set({"distributed.worker.multiprocessing-method": "fork"}):
            # CRITICAL: a worker whose heartbeat meets the scheduler closing at a Ctrl-C logs
            # that as an ERROR with a traceback; a worker's real failure reaches the driver
            # anyway (the future's exception becomes the rows' reason)
            # each worker steps its batches on its share of the cores (inherited at the fork)
            os.environ[THREADS_ENV] = str(max(1, default_threads() // workers))
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
    finally:
        signal.signal(signal.SIGINT, handler)
        if threads_before is None:
            os.environ.pop(THREADS_ENV, None)
        else:
            os.environ[THREADS_ENV] = threads_before
    return Client(cluster), cluster


def _on_dask(chunks: Iterator[list[Sample]], take: Callable[[Rows], None], run_task: RunTask,
             error_row: ErrorRow, connected: tuple[Any, Any], *, workers: int,
             log_dir: str | None) -> bool:
    """Run the chunks on Dask, a bounded number in flight; True if interrupted."""
    from distributed import as_completed

    client, cluster = connected
    interrupted = False
    pending: dict[str, tuple[Any, list[Sample]]] = {}
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
        ahead = IN_FLIGHT_PER_WORKER * n_workers

        def submit(chunk: list[Sample]) -> Any:
            future = client.submit(run_task, chunk, log_dir=log_dir, pure=False,
                                   retries=TASK_RETRIES)
            pending[future.key] = (future, chunk)
            return future

        stream = as_completed([submit(c) for c in itertools.islice(chunks, ahead)])
        for future in stream:
            _, chunk = pending.pop(future.key)
            try:
                batch_rows = future.result()
            except Exception as exc:  # the worker died under it (KilledWorker, ...)
                if len(chunk) > 1:  # each sample alone: only the one that kills fails
                    for sample in chunk:
                        stream.add(submit([sample]))
                    batch_rows = []
                else:
                    batch_rows = [error_row(s, "error", f"{type(exc).__name__}: {exc}")
                                  for s in chunk]
            future.release()
            take(batch_rows)
            nxt = next(chunks, None)
            if nxt is not None:
                stream.add(submit(nxt))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        try:
            if interrupted:
                client.cancel([f for f, _ in pending.values()])
            client.close()
            if cluster is not None:
                cluster.close()
        except KeyboardInterrupt:  # a second Ctrl-C: leave the workers to die with us
            interrupted = True
    return interrupted
