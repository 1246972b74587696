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
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from afsmc.errors import UserError
from afsmc.sim.outcome import LATE_INTERRUPT
from afsmc.sweep.file import Sample

__all__ = [
    "BATCH_STEPS",
    "MAX_BATCH",
    "METRIC_COLUMNS",
    "arm_metric_columns",
    "default_batch",
    "metric_columns",
    "row_error",
    "run_sample",
    "run_samples",
    "run_sweep",
    "steps_of",
]

METRIC_COLUMNS = ("max_abs_e_x", "max_abs_e_y", "rms_e", "max_abs_tau", "chattering_1",
                  "chattering_2", "max_abs_tau_1_late", "max_abs_tau_2_late")


def arm_metric_columns(m: int, n: int) -> tuple[str, ...]:
    """The columns a row of an arm from an MJCF (m task axes, n joints) has beside
    ``METRIC_COLUMNS``: the third axis, every joint beyond the second, and ``max_e``, the
    largest Euclidean |e| after the transient (``afsmc.metrics.summary``)."""
    from afsmc.metrics import axis_names

    joints = range(3, n + 1)  # m: the task's (a pose's 6, a pointed axis's 5: their turns too)
    return (*(f"max_abs_e_{a}" for a in axis_names(m)[2:]), *(f"chattering_{j}" for j in joints),
            *(f"max_abs_tau_{j}_late" for j in joints), "max_e",
            *(("max_e_o",) if m > 3 else ()))


def _task_m(task: Any, chain_m: int) -> int:
    """The task axes of a scenario's ``task`` on an arm whose tool point has ``chain_m``."""
    return 6 if task == "pose" else (5 if isinstance(task, dict) else chain_m)


def metric_columns(samples: list[Sample]) -> tuple[str, ...]:
    """The metric columns of the rows of ``samples``: ``METRIC_COLUMNS``, and those of every
    arm from an MJCF and task that a sample runs (an arm that cannot be loaded adds none: its
    rows say why)."""
    import json

    from afsmc.arm.chain import arm_source, load_arm
    from afsmc.scenario.sources import MJCF_ARM, source_of

    arms = {(json.dumps(s.scenario["plant"]["arm"], sort_keys=True),
             json.dumps(s.scenario.get("task", "position"))): s.scenario
            for s in samples if source_of(s.scenario) is MJCF_ARM}
    extra: dict[str, None] = {}
    for scenario in arms.values():
        try:
            _, chain = load_arm(arm_source(scenario["plant"]["arm"]))
        except (UserError, KeyError, TypeError):
            continue
        m = _task_m(scenario.get("task", "position"), chain.m)
        extra.update(dict.fromkeys(arm_metric_columns(m, chain.n)))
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
    alone); ``wall_s`` of a batched row is its share of the batch's wall time. Without logs a
    batch keeps no series: each row is accumulated as the batch runs
    (``afsmc.sim.batch.batch_rows``, the same numbers)."""
    from afsmc.scenario.files import scenario_from_dict
    from afsmc.scenario.runs import prepare
    from afsmc.sim.batch import batch_key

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
        rows.update(_run_group(group, log_dir))
        share = (time.perf_counter() - t0) / len(group)
        for sample, _, _ in group:
            rows[sample.run_id].setdefault("wall_s", share)
    return [rows[s.run_id] for s in samples]


def _run_group(group: list[tuple[Sample, Any, Any]], log_dir: str | None
               ) -> dict[int, dict[str, Any]]:
    """The rows of samples that share a compiled batch."""
    from afsmc.log.logged_run import LoggedRun, log_result
    from afsmc.sim.batch import BatchReset, batch_rows, simulate_batch
    from afsmc.sim.threads import default_threads

    kwargs = [p.kwargs for _, _, p in group]
    threads = default_threads()  # this process's cores (a local cluster's worker: its share)
    try:
        if log_dir is None:
            done = [LoggedRun(r, row, None) for r, row in batch_rows(kwargs, threads=threads)]
        else:
            done = simulate_batch(kwargs, full=True, threads=threads)
    except BatchReset:  # MuJoCo reset the shared state: each run alone, as it would be
        return {sample.run_id: run_sample(sample, log_dir) for sample, _, _ in group}
    results = [d.result if log_dir is None else d for d in done]
    if any(r.info.get(LATE_INTERRUPT) for r in results):  # Ctrl-C as the batch ended
        raise KeyboardInterrupt
    rows = {}
    for (sample, scn, prepared), item in zip(group, done, strict=True):
        try:
            if log_dir is not None:  # what the log records about the setup
                prepared.annotate(item)
                item = log_result(scn, item, _log_path(log_dir, scn))
            rows[sample.run_id] = _row(sample, item)
        except Exception as exc:
            rows[sample.run_id] = _error_row(sample, "error", f"{type(exc).__name__}: {exc}")
    return rows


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


#: the most runs a task steps together: a batch's memory grows with its members (their
#: MuJoCo models, ~0.6 MB each on the paper arm) and its per-run cost flattens out above 16
MAX_BATCH = 64
#: the most member-steps a task holds (a member's own inputs, noise or a disturbance, are
#: ~64-128 bytes a step): long runs go in smaller batches
BATCH_STEPS = 1_000_000


def default_batch(total: int, workers: int, steps: int = 0) -> int:
    """Samples per task: about ten tasks per worker (progress and balance), at least 16 runs
    per batch (the per-run cost of a batch flattens out above that), at most ``MAX_BATCH``,
    and fewer for runs of many ``steps`` (at most ``BATCH_STEPS`` member-steps, at least 4
    runs): a task's memory does not grow with the sweep."""
    cap = MAX_BATCH if steps <= 0 else max(4, min(MAX_BATCH, BATCH_STEPS // steps))
    return max(1, min(total, max(min(16, cap), math.ceil(total / (10 * max(workers, 1)))),
                      cap))


def steps_of(sample: Sample) -> int:
    """Control steps of a sample's run, from its scenario (0 if it does not say)."""
    scn = sample.scenario
    try:
        return round(float(scn["duration"]) / float(scn["dt"])) + 1
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return 0


def _error_row(sample: Sample, status: str, message: str) -> dict[str, Any]:
    """The row of a sample that produced no metrics."""
    return {"run_id": sample.run_id, "base": sample.base, **sample.values, "status": status,
            "message": message,
            "controller": (sample.scenario.get("controller") or {}).get("type", "")}


def run_sweep(samples: Sequence[Sample], *, workers: int, scheduler: str | None = None,
              log_dir: str | None = None,
              on_row: Callable[[dict[str, Any], int, int], None] | None = None,
              batch: int | None = None, keep: bool = True
              ) -> tuple[list[dict[str, Any]], bool]:
    """Run every sample; returns (rows in run-id order, interrupted?). ``workers=0``: serial,
    in this process. ``on_row(row, done, total)`` is called as each row arrives. ``batch``:
    samples per task, stepped together (``run_samples``; default ``default_batch``).
    ``keep=False``: the rows reach ``on_row`` only (returns []). ``afsmc.sweep.drive``."""
    from afsmc.sweep.drive import drive

    size = batch or default_batch(len(samples), workers,
                                  steps_of(samples[0]) if len(samples) else 0)
    return drive(samples, size=size, run_task=run_samples, error_row=_error_row,
                 warm=_warm_engine, workers=workers, scheduler=scheduler, log_dir=log_dir,
                 on_row=on_row, keep=keep)
