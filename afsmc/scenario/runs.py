"""A scenario as a run: ``prepare`` gives the arguments of ``simulate`` (checked and built) and
what the run's result is annotated with; ``run_scenario`` runs it; ``load_checked`` reads a
file and checks it. A sweep, a logged run or a study goes through here, for every arm.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.errors import UserError
from afsmc.scenario.build import annotate, build, run
from afsmc.scenario.schema import Scenario
from afsmc.sim.result import RunResult

__all__ = ["Prepared", "check_scenario", "load_checked", "prepare", "run_batch", "run_scenario"]


@dataclass
class Prepared:
    """A checked, built scenario: ``kwargs`` for ``afsmc.sim.simulate.simulate`` (or one
    member of ``simulate_batch``), ``annotate(result)`` what its log records of the setup."""

    kwargs: dict[str, Any]
    annotate: Callable[[RunResult], RunResult]


def prepare(scn: Scenario) -> Prepared:
    """Check and build ``scn`` (``UserError`` on a path, gain or arm it refuses)."""
    setup = build(scn)
    return Prepared(setup.simulate_kwargs(), lambda result: annotate(result, setup))


def check_scenario(scn: Scenario) -> None:
    """The checks of ``scn`` that need its arm (``UserError`` naming the field), nothing run:
    the reach, the singularity margin, the start, the gains."""
    build(scn)


def run_scenario(scn: Scenario, *, progress=None, backend: str | None = None,
                 engine: str = "auto") -> RunResult:
    """Check, build and simulate ``scn``; ``backend``: the paper arm's plant backend
    (``mujoco`` or ``analytic``; any other arm runs on MuJoCo only)."""
    return run(scn, progress=progress, backend=backend, engine=engine)


def load_checked(path, overrides=None) -> Scenario:
    """``files.load_scenario`` plus the checks that need the arm; errors name the file and the
    field."""
    from afsmc.scenario.files import load_scenario

    scn = load_scenario(path, overrides)
    try:
        check_scenario(scn)
    except UserError as exc:
        raise UserError(f"{Path(path).name}: {exc}") from None
    return scn


def run_batch(scns: list[Scenario], *, full: bool = True, progress=None) -> list[RunResult]:
    """Check and build each scenario and run them as one batch on the compiled engine
    (``simulate_batch``: one arm, time step and length; ``ValueError`` otherwise)."""
    from afsmc.sim.batch import simulate_batch

    built = [prepare(scn) for scn in scns]
    results = simulate_batch([p.kwargs for p in built], full=full, progress=progress)
    return [p.annotate(res) for p, res in zip(built, results, strict=True)]
