"""One scenario, run and logged: the step shared by ``run``, ``reproduce`` and ``sweep``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from afsmc import __version__, log, metrics
from afsmc.scenario.files import to_yaml
from afsmc.scenario.runs import run_scenario
from afsmc.scenario.schema import Scenario
from afsmc.sim.result import RunResult

__all__ = ["LoggedRun", "default_log_path", "log_result", "run_and_log", "versions"]


def versions() -> dict[str, str]:
    """The software that made a run, as the log records it."""
    import mujoco

    return {"afsmc": __version__, "mujoco": mujoco.__version__}


@dataclass
class LoggedRun:
    result: RunResult
    metrics: dict[str, float]
    path: Path | None
    write_seconds: float = 0.0


def default_log_path(scn: Scenario, root: Path | str = "logs") -> Path:
    return Path(scn.log.path) if scn.log.path else Path(root) / f"{scn.name}.mcap"


def run_and_log(scn: Scenario, out: Path | str | None, *, progress=None,
                backend: str | None = None, write=None) -> LoggedRun:
    """Simulate ``scn``; write its log to ``out`` (None: no log). The log is written even for
    a failed or interrupted run, so what happened can be inspected. ``write``: what writes it
    (default ``afsmc.log.write``; ``afsmc run --live`` passes a server's publish_and_write)."""
    return log_result(scn, run_scenario(scn, progress=progress, backend=backend), out,
                      write=write)


def log_result(scn: Scenario, result: RunResult, out: Path | str | None, *,
               write=None) -> LoggedRun:
    """The metrics row of a finished run of ``scn``, and its log written to ``out`` (None: no
    log): what ``run_and_log`` does after the run, also for the runs of a batch."""
    import time

    row = metrics.summary(result.t, result.e, result.tau, result.dt) if result.steps else {}
    if out is None:
        return LoggedRun(result, row, None)
    t0 = time.perf_counter()
    spec = result.info.get("controller_spec")  # the law's gains as run (a pose's defaults
    if spec is not None:  # scaled per axis): the logged scenario reruns the same law
        scn = scn.model_copy(update={"controller": spec})
    path = (write or log.write)(out, result, scenario_yaml=to_yaml(scn),
                                model_xml=result.info.get("model_xml"),  # type: ignore[arg-type]
                                metrics=row, every=scn.log.every,
                                viewer_rate=scn.log.viewer_rate, versions=versions())
    return LoggedRun(result, row, path, time.perf_counter() - t0)
