"""Running a sweep's samples, on Dask (``afsmc sweep``); the sweep file and its samples:
``afsmc.sweep.file``.

The engine is dask.distributed: by default a ``LocalCluster`` of N single-threaded worker
processes; ``scheduler="tcp://host:8786"`` sends the same tasks to an existing cluster. Each task
is a batch of samples (plain dicts: the resolved scenarios); a worker builds them, steps those
that can share one MuJoCo model together on the compiled engine (``afsmc.sim.batch``), and
returns one metrics row per sample, the row the sample gives when run alone. A failed, diverged
or invalid sample is a row with its status; it never stops the sweep.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from afsmc.errors import UserError
from afsmc.sim.outcome import LATE_INTERRUPT
from afsmc.sweep.file import Sample

__all__ = ["METRIC_COLUMNS", "arm_metric_columns", "default_batch", "metric_columns",
           "row_error", "run_sample", "run_samples", "run_sweep"]

METRIC_COLUMNS = ("max_abs_e_x", "max_abs_e_y", "rms_e", "max_abs_tau", "chattering_1",
                  "chattering_2", "max_abs_tau_1_late", "max_abs_tau_2_late")


def arm_metric_columns(m: int, n: int) -> tuple[str, ...]:
    """The columns a row of an arm from an MJCF (m task axes, n joints) has beside
    ``METRIC_COLUMNS``: the third axis, every joint beyond the second, and ``max_e``, the
    largest Euclidean |e| after the transient (``afsmc.metrics.summary``)."""
    joints = range(3, n + 1)
    return (*(("max_abs_e_z",) if m == 3 else ()), *(f"chattering_{j}" for j in joints),
            *(f"max_abs_tau_{j}_late" for j in joints), "max_e")


def metric_columns(samples: list[Sample]) -> tuple[str, ...]:
    """The metric columns of the rows of ``samples``: ``METRIC_COLUMNS``, and those of every
    arm from an MJCF that a sample runs (an arm that cannot be loaded adds none: its rows say
    why)."""
    import json

    from afsmc.arm.chain import arm_source, load_arm
    from afsmc.scenario.sources import MJCF_ARM, source_of

    arms = {json.dumps(s.scenario["plant"]["arm"], sort_keys=True): s.scenario["plant"]["arm"]
            for s in samples if source_of(s.scenario) is MJCF_ARM}
    extra: dict[str, None] = {}
    for arm in arms.values():
        try:
            _, chain = load_arm(arm_source(arm))
        except (UserError, KeyError, TypeError):
            continue
        extra.update(dict.fromkeys(arm_metric_columns(chain.m, chain.n)))
    return (*METRIC_COLUMNS, *extra)


def _num(row: dict[str, Any], key: str) -> float:
    v = row.get(key)
    return float(v) if isinstance(v, (int, float)) else math.nan


def row_error(row: dict[str, Any]) -> float:
    """The larger of a row's max |e_x|, max |e_y| after the transient, and max |e_z| on a
    spatial arm (m); NaN where they are missing."""
    axes = ["max_abs_e_x", "max_abs_e_y", *(["max_abs_e_z"] if "max_abs_e_z" in row else [])]
    return max(_num(row, k) for k in axes)


def run_sample(sample: Sample, log_dir: str | None = None) -> dict[str, Any]:
    """Run one sample (in a worker or in-process); always returns a row, never raises."""
    from afsmc.scenario.files import scenario_from_dict
    from afsmc.scenario.runs import prepare

    t0 = time.perf_counter()
    try:
        scn = scenario_from_dict(sample.scenario, source=f"run {sample.run_id}",
                                 imports=True)  # a sample of the sweep file the user runs
        prepared = prepare(scn)  # its preflight refuses a bad path, gain or arm (UserError)
    except UserError as exc:
        row = _error_row(sample, "invalid", str(exc))
    except Exception as exc:  # a bug in one sample must not stop the sweep
        row = _error_row(sample, "error", f"{type(exc).__name__}: {exc}")
    else:
        row = _run_alone(sample, scn, prepared, log_dir)
    row["wall_s"] = time.perf_counter() - t0
    return row


def _run_alone(sample: Sample, scn: Any, prepared: Any, log_dir: str | None) -> dict[str, Any]:
    """The row of one prepared sample run on its own (what ``run_and_log`` does), never
    raising but for a Ctrl-C."""
    from afsmc.log.logged_run import log_result
    from afsmc.sim.simulate import simulate

    try:
        result = prepared.annotate(simulate(**prepared.kwargs))
        logged = log_result(scn, result, _log_path(log_dir, scn))
        if logged.result.info.get(LATE_INTERRUPT):  # Ctrl-C as the run ended: stop the sweep
            raise KeyboardInterrupt
        return _row(sample, logged)
    except UserError as exc:
        return _error_row(sample, "invalid", str(exc))
    except Exception as exc:  # a bug in one sample must not stop the sweep
        return _error_row(sample, "error", f"{type(exc).__name__}: {exc}")


def run_samples(samples: list[Sample], log_dir: str | None = None) -> list[dict[str, Any]]:
    """Run a batch of samples (one Dask task): the samples that can share a compiled batch
    (``afsmc.sim.batch.batch_key``) are stepped together in one MuJoCo model, the others run
    alone. The rows are those ``run_sample`` gives (a run in a batch computes what it computes
    alone); ``wall_s`` of a batched row is its share of the batch's wall time."""
    from afsmc.log.logged_run import log_result
    from afsmc.scenario.files import scenario_from_dict
    from afsmc.scenario.runs import prepare
    from afsmc.sim.batch import BatchReset, batch_key, simulate_batch

    rows: dict[int, dict[str, Any]] = {}
    groups: dict[tuple, list[tuple[Sample, Any, Any]]] = {}
    for sample in samples:
        t0 = time.perf_counter()
        try:
            scn = scenario_from_dict(sample.scenario, source=f"run {sample.run_id}",
                                     imports=True)
            prepared = prepare(scn)
            key = batch_key(prepared.kwargs)
        except UserError as exc:
            rows[sample.run_id] = _error_row(sample, "invalid", str(exc))
        except Exception as exc:
            rows[sample.run_id] = _error_row(sample, "error", f"{type(exc).__name__}: {exc}")
        else:
            if key is not None:
                groups.setdefault(key, []).append((sample, scn, prepared))
                continue
            # run alone, from what was built (not validated and built a second time)
            rows[sample.run_id] = _run_alone(sample, scn, prepared, log_dir)
        rows[sample.run_id]["wall_s"] = time.perf_counter() - t0
    for group in groups.values():
        t0 = time.perf_counter()
        try:
            results = simulate_batch([p.kwargs for _, _, p in group], full=log_dir is not None)
        except BatchReset:  # MuJoCo reset the shared state: each run alone, as it would be
            for sample, _, _ in group:
                rows[sample.run_id] = run_sample(sample, log_dir)
            continue
        if any(r.info.get(LATE_INTERRUPT) for r in results):  # Ctrl-C as the batch ended
            raise KeyboardInterrupt
        for (sample, scn, prepared), result in zip(group, results, strict=True):
            try:
                if log_dir is not None:  # what the log records about the setup
                    prepared.annotate(result)
                logged = log_result(scn, result, _log_path(log_dir, scn))
                rows[sample.run_id] = _row(sample, logged)
            except Exception as exc:
                rows[sample.run_id] = _error_row(sample, "error",
                                                 f"{type(exc).__name__}: {exc}")
        share = (time.perf_counter() - t0) / len(group)
        for sample, _, _ in group:
            rows[sample.run_id]["wall_s"] = share
    return [rows[s.run_id] for s in samples]


def _log_path(log_dir: str | None, scn) -> Path | None:
    return None if log_dir is None else Path(log_dir) / f"{scn.name}.mcap"


def _row(sample: Sample, logged) -> dict[str, Any]:
    """The results.csv row of a finished run."""
    row: dict[str, Any] = {"run_id": sample.run_id, "base": sample.base, **sample.values}
    row["controller"] = logged.result.controller
    row["status"] = logged.result.status
    row["message"] = logged.result.message
    r = logged.result
    extra = arm_metric_columns(r.e.shape[1], r.tau.shape[1]) if r.steps else ()
    for key in (*METRIC_COLUMNS, *extra):  # every axis and joint of the arm, max_e
        row[key] = float(logged.metrics.get(key, float("nan")))
    return row


def _warm_engine() -> None:
    """Load the compiled engine (numba's cached machine code) in this process."""
    from afsmc.scenario.files import load_scenario
    from afsmc.scenario.runs import prepare
    from afsmc.scenario.shipped import scenario_path
    from afsmc.sim.batch import simulate_batch

    scn = load_scenario(scenario_path("paper/step3_2_afsmc80.yaml"), [("duration", 0.002)])
    simulate_batch([prepare(scn).kwargs], full=False)


def default_batch(total: int, workers: int) -> int:
    """Samples per task: about ten tasks per worker (progress and balance), at least 16 runs
    per batch (the per-run cost of a batch flattens out above that), at most 256."""
    return max(1, min(total, max(16, math.ceil(total / (10 * max(workers, 1)))), 256))


def _error_row(sample: Sample, status: str, message: str) -> dict[str, Any]:
    """The row of a sample that produced no metrics."""
    return {"run_id": sample.run_id, "base": sample.base, **sample.values, "status": status,
            "message": message,
            "controller": (sample.scenario.get("controller") or {}).get("type", "")}


def run_sweep(samples: list[Sample], *, workers: int, scheduler: str | None = None,
              log_dir: str | None = None,
              on_row: Callable[[dict[str, Any], int, int], None] | None = None,
              batch: int | None = None) -> tuple[list[dict[str, Any]], bool]:
    """Run every sample; returns (rows in run-id order, interrupted?). ``workers=0``: serial,
    in this process. ``on_row(row, done, total)`` is called as each row arrives. ``batch``:
    samples per task, stepped together (``run_samples``; default ``default_batch``)."""
    rows: list[dict[str, Any]] = []
    total = len(samples)
    size = batch or default_batch(total, workers)
    if size < 1:
        raise UserError("--batch: must be >= 1")
    chunks = [samples[i:i + size] for i in range(0, total, size)]
    interrupted = False

    def take(batch_rows: list[dict[str, Any]]) -> None:
        for row in batch_rows:
            if row["status"] == "interrupted":  # a Ctrl-C inside a run: not a finished row
                raise KeyboardInterrupt
            rows.append(row)
            if on_row:
                on_row(row, len(rows), total)

    if workers == 0 and scheduler is None:
        try:
            for chunk in chunks:
                take(run_samples(chunk, log_dir))
        except KeyboardInterrupt:
            interrupted = True
        return sorted(rows, key=lambda r: r["run_id"]), interrupted

    import dask
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # workers start with SIGINT ignored (inherited across exec), so a Ctrl-C at the
        # terminal, which reaches the whole process group, stops only this driver: it cancels
        # the tasks and closes the cluster, and no worker dies printing a traceback
        handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            # workers are forked from this process once it has loaded the compiled engine:
            # a spawned worker would import everything and load the kernels again (~2 s each)
            _warm_engine()
            with dask.config.set({"distributed.worker.multiprocessing-method": "fork"}):
                # CRITICAL: a worker whose heartbeat meets the scheduler closing at a Ctrl-C
                # logs that as an ERROR with a traceback; a worker's real failure reaches the
                # driver anyway (the future's exception becomes the rows' reason)
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=True, dashboard_address=None,
                                       silence_logs=50)
        finally:
            signal.signal(signal.SIGINT, handler)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="5s")
        except OSError as exc:
            raise UserError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    futures = []
    try:
        futures = client.map(run_samples, chunks, log_dir=log_dir, pure=False)
        chunk_of = {f.key: c for f, c in zip(futures, chunks, strict=True)}
        for future in as_completed(futures):
            try:
                batch_rows = future.result()
            except Exception as exc:  # the worker died under it (KilledWorker, ...): rows
                batch_rows = [_error_row(s, "error", f"{type(exc).__name__}: {exc}")
                              for s in chunk_of[future.key]]
            take(batch_rows)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        try:
            if interrupted:
                client.cancel(futures)
            client.close()
            if cluster is not None:
                cluster.close()
        except KeyboardInterrupt:  # a second Ctrl-C: leave the workers to die with us
            interrupted = True
    return sorted(rows, key=lambda r: r["run_id"]), interrupted
