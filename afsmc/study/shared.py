"""What the studies share: the paper's laws and scenarios, and one way to run many scenarios.

Every study builds resolved raw scenario dicts and runs them through ``run_sweep`` (the sweep
entry point, so the studies take whatever engine it uses: serial, a Dask LocalCluster, batched
runs). ``StudyRunner`` keeps one LocalCluster for a whole study instead of one per call.
"""

from __future__ import annotations

import csv
import math
import re
import signal
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from afsmc.paper.claims import LawMetrics
from afsmc.paper.results import PAPER_RESULTS, STEP_SCENARIOS
from afsmc.scenario.files import apply_overrides, read_yaml
from afsmc.scenario.shipped import PAPER_STEPS, scenario_path
from afsmc.scenario.sources import PAPER_ARM, source_of
from afsmc.sweep.execute import row_error, run_sweep
from afsmc.sweep.file import Sample

__all__ = [
    "PAPER_LAWS",
    "PAPER_STEP",
    "StudyInterrupted",
    "StudyRunner",
    "arm_of",
    "error_of",
    "late_torque_of",
    "law_metrics",
    "law_raw",
    "paper_error",
    "paper_raw",
    "slug",
    "with_chattering",
    "write_csv",
]

#: The paper's five laws (controller.type), in the order of its section 7.
PAPER_STEP = {law: step for step, (law, _) in PAPER_STEPS.items()}  # law -> paper step
PAPER_LAWS = tuple(PAPER_STEP)
#: the paper step whose scenario is the base condition of a law that is not the paper's (every
#: paper scenario has the same path, start, disturbance and arm: only the controller differs)
BASE_STEP = "3-2"


class StudyInterrupted(Exception):
    """Ctrl-C during a study: what finished has been written."""


def paper_raw(law: str, **overrides: Any) -> dict[str, Any]:
    """The shipped paper scenario of ``law`` as a raw dict, with dotted-key overrides."""
    raw = read_yaml(scenario_path(STEP_SCENARIOS[PAPER_STEP[law]]))
    return apply_overrides(raw, list(overrides.items()))


def law_raw(law: str, scenario: str | None = None, **overrides: Any) -> dict[str, Any]:
    """The base condition of ``law`` as a raw dict, with dotted-key overrides.

    No ``scenario``: a paper law runs its shipped paper scenario, any other law the paper's
    path, start, disturbance and arm (step 3-2's scenario) with its own Spec's defaults. With
    ``scenario`` (a file): everything but the controller is that file's; a law gets the file's
    controller section when it is the file's law, a paper law otherwise its paper gains, any
    other law its Spec's defaults. The arm is the scenario's (the shipped two-link arm unless
    the file says otherwise). On an arm from an MJCF (``plant.arm``, ``afsmc study --arm``)
    there are no paper gains: a law that is not the file's gets its arm Spec's defaults with
    the file's keys that every arm law shares (lambda, nullspace, regularisation), and an event
    after the run's end is left out (the run ends before it happens).
    """
    if scenario is None and law in PAPER_STEP:
        return paper_raw(law, **overrides)
    base = read_yaml(scenario) if scenario is not None else read_yaml(
        scenario_path(STEP_SCENARIOS[BASE_STEP]))
    own = base.get("controller") if isinstance(base.get("controller"), dict) else None
    if scenario is not None and own is not None and _same_law(str(own.get("type")), law):
        controller = own
    elif source_of(base) is not PAPER_ARM:  # no paper gains there
        controller = {"type": law, **{k: v for k, v in (own or {}).items()
                                      if k in _arm_shared_keys()}}
    elif law in PAPER_STEP:
        controller = paper_raw(law)["controller"]
    else:
        controller = {"type": law}
    raw = apply_overrides(dict(base, controller=controller), list(overrides.items()))
    return _events_within(raw)


def _arm_shared_keys() -> set[str]:
    """The keys of an arm law's section that every arm law has (not gains of its own)."""
    from afsmc.control.spec import LawSpec

    return {f.alias or name for name, f in LawSpec.model_fields.items() if name != "type"}


def _events_within(raw: dict[str, Any]) -> dict[str, Any]:
    """A scenario without the ``plant.events`` that come after its run ends."""
    plant, end = raw.get("plant"), raw.get("duration")
    events = plant.get("events") if isinstance(plant, dict) else None
    if not isinstance(plant, dict) or not isinstance(events, list) or not isinstance(
            end, (int, float)):
        return raw
    kept = [ev for ev in events if not (isinstance(ev, dict) and isinstance(ev.get("t"), (
        int, float)) and ev["t"] > end)]
    return raw if len(kept) == len(events) else dict(raw, plant=dict(plant, events=kept))


def arm_of(scenario: str | None) -> str | None:
    """The arm from an MJCF that a base scenario file names (a shipped arm's name, or its
    MJCF file's stem); None for the paper's two-link arm."""
    if scenario is None:
        return None
    raw = read_yaml(scenario)
    if source_of(raw) is PAPER_ARM:
        return None
    arm = raw["plant"]["arm"]
    return arm if isinstance(arm, str) else Path(str(arm.get("mjcf", "arm"))).stem


def _same_law(a: str, b: str) -> bool:
    from afsmc.control.registry import UnknownLaw, resolve_law

    try:
        return resolve_law(a, imports=True) is resolve_law(b, imports=True)
    except UnknownLaw:
        return a == b


def slug(law: str) -> str:
    """A law's name as a file or run name (``my_pkg.laws:MyLaw`` -> ``my_pkg.laws_MyLaw``)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", law)


def paper_error(law: str) -> tuple[float, float] | None:
    """The paper's max |e_x|, |e_y| after convergence (m) for ``law``; None for a law that is
    not the paper's."""
    if law not in PAPER_STEP:
        return None
    pr = next(p for p in PAPER_RESULTS if p.step == PAPER_STEP[law])
    return pr.max_e_x, pr.max_e_y


def _num(row: dict[str, Any], key: str) -> float:
    v = row.get(key)
    return float(v) if isinstance(v, (int, float)) else math.nan


def _over_joints(row: dict[str, Any], key: str) -> float:
    """The largest of a per-joint metric (``key`` with {} for the joint's number) over a row's
    joints: the paper arm's two, every joint of an arm from an MJCF."""
    values = [_num(row, key.format(1)), _num(row, key.format(2))]
    while key.format(len(values) + 1) in row:
        values.append(_num(row, key.format(len(values) + 1)))
    return max(values)


def error_of(row: dict[str, Any]) -> float:
    """The larger of max |e_x|, max |e_y| (and max |e_z| on a spatial arm) after convergence
    (m); NaN unless the run was ok."""
    if row.get("status") != "ok":
        return math.nan
    return row_error(row)


def with_chattering(row: dict[str, Any]) -> dict[str, Any]:
    """The row with ``chattering``: the largest of the joints' chattering indices C_j
    (afsmc.metrics, N m per control step), the one number a study ranks laws by."""
    return dict(row, chattering=_over_joints(row, "chattering_{}"))


def late_torque_of(row: dict[str, Any]) -> float:
    """The peak |tau| over every joint after convergence (N m); NaN unless the run was ok."""
    if row.get("status") != "ok":
        return math.nan
    return _over_joints(row, "max_abs_tau_{}_late")


def law_metrics(rows: Sequence[dict[str, Any]]) -> LawMetrics | None:
    """One law's metrics over a set of runs (the worst of each), None if any run failed."""
    if not rows or any(r.get("status") != "ok" for r in rows):
        return None
    return LawMetrics(error=max(error_of(r) for r in rows),
                      chattering=max(_num(r, "chattering") for r in rows),
                      peak_torque=max(late_torque_of(r) for r in rows))


class StudyRunner:
    """Runs lists of (values, raw scenario) through ``run_sweep``; a context manager.

    ``workers=0``: serial in this process. ``workers > 0``: one LocalCluster for the whole
    study (started on entry, closed on exit), or ``scheduler``: an existing one.
    """

    def __init__(self, *, workers: int = 0, scheduler: str | None = None,
                 quiet: bool = False, journal: Path | None = None) -> None:
        """``journal``: every finished run's row appended there as it arrives
        (``afsmc.study.journal``)."""
        from afsmc.study.journal import Journal

        self.workers = workers
        self.scheduler = scheduler
        self.quiet = quiet
        self.journal = Journal(journal) if journal is not None else None
        self._cluster: Any = None
        self._next_id = 0

    def __enter__(self) -> StudyRunner:
        if self.workers > 0 and self.scheduler is None:
            from distributed import LocalCluster

            handler = signal.signal(signal.SIGINT, signal.SIG_IGN)  # workers ignore Ctrl-C
            try:
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None,
                                             silence_logs=50)
            finally:
                signal.signal(signal.SIGINT, handler)
            self.scheduler = self._cluster.scheduler_address
        return self

    def __exit__(self, *exc: object) -> None:
        if self.journal is not None:
            self.journal.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def say(self, message: str) -> None:
        if not self.quiet:
            print(message, file=sys.stderr, flush=True)

    def run(self, items: Sequence[tuple[dict[str, Any], dict[str, Any]]], *, label: str,
            log_dir: str | None = None,
            on_row: Callable[[dict[str, Any], int, int], None] | None = None,
            batch: int | None = None) -> list[dict[str, Any]]:
        """Run each (values, raw scenario); rows in the order given, each with its values.
        ``batch``: runs per task (default: ``run_sweep``'s). Raises ``StudyInterrupted`` on
        Ctrl-C (after ``on_row`` saw the finished rows)."""
        samples = []
        for values, raw in items:
            scenario = dict(raw, name=f"{slug(label)}_{self._next_id:05d}")
            samples.append(Sample(self._next_id, label, dict(values), scenario))
            self._next_id += 1
        journal = self.journal

        def each(row: dict[str, Any], done: int, total: int) -> None:
            if journal is not None:
                journal.add(label, row)
            if on_row is not None:
                on_row(row, done, total)

        rows, interrupted = run_sweep(samples, workers=0 if self.scheduler is None else 1,
                                      scheduler=self.scheduler, log_dir=log_dir, on_row=each,
                                      batch=batch)
        if interrupted:
            raise StudyInterrupted(label)
        by_id = {r["run_id"]: with_chattering(r) for r in rows}
        return [by_id[s.run_id] for s in samples]


def write_csv(path: Path, rows: Iterable[dict[str, Any]], columns: Sequence[str]) -> Path:
    """Rows as CSV (floats with 6 significant digits, NaN as empty)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([_cell(row.get(c, "")) for c in columns])
    return path


def _cell(v: Any) -> Any:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return v
