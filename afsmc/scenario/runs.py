"""A scenario as a run, for every arm: ``prepare`` gives the arguments of ``simulate`` (checked
and built) and what the run's result is annotated with; ``run_scenario`` runs it.

The paper arm's scenario (``schema.Scenario``, built by ``build``) and an MJCF arm's
(``arm_schema.ArmScenario``, built by ``arm_build``) are still two schemas; this module is the
one place above them that tells them apart, so that a sweep, a logged run or a study asks it
and never which kind of arm a scenario is.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from afsmc.errors import UserError
from afsmc.scenario.arm_schema import AnyScenario, ArmScenario
from afsmc.sim.result import RunResult

__all__ = ["Prepared", "check_scenario", "load_checked", "prepare", "run_scenario"]


@dataclass
class Prepared:
    """A checked, built scenario: ``kwargs`` for ``afsmc.sim.simulate.simulate`` (or one
    member of ``simulate_batch``), ``annotate(result)`` what its log records of the setup."""

    kwargs: dict[str, Any]
    annotate: Callable[[RunResult], RunResult]


def prepare(scn: AnyScenario) -> Prepared:
    """Check and build ``scn`` (its preflight: ``UserError`` on a path, gain or arm it
    refuses)."""
    if isinstance(scn, ArmScenario):
        from afsmc.scenario.arm_build import arm_run_of

        setup, kwargs = arm_run_of(scn)

        def annotate_arm(result: RunResult) -> RunResult:
            result.info.update(setup.info)
            return result

        return Prepared(kwargs, annotate_arm)
    from afsmc.scenario.build import annotate, build

    built = build(scn)
    return Prepared(built.simulate_kwargs(), lambda result: annotate(result, built))


def check_scenario(scn: AnyScenario) -> None:
    """The preflight of ``scn`` alone (``UserError`` naming the field), nothing built to run:
    the reach, the singularity margin, the gains."""
    if isinstance(scn, ArmScenario):
        from afsmc.scenario.arm_build import arm_preflight

        arm_preflight(scn)
    else:
        from afsmc.scenario.preflight import preflight

        preflight(scn)


def run_scenario(scn: AnyScenario, *, progress=None, backend: str | None = None,
                 engine: str = "auto") -> RunResult:
    """Check, build and simulate ``scn``; ``backend``: the paper arm's plant backend
    (``mujoco`` or ``analytic``; any other arm runs on MuJoCo only)."""
    if isinstance(scn, ArmScenario):
        from afsmc.scenario.arm_build import run_arm

        if backend not in (None, "mujoco"):
            raise UserError(f"--backend {backend}: an arm from an MJCF runs on MuJoCo only")
        return run_arm(scn, progress=progress, engine=engine)
    from afsmc.scenario.build import run

    return run(scn, progress=progress, backend=backend)


def load_checked(path, overrides=None) -> AnyScenario:
    """``scenario_file.load_scenario`` plus ``preflight`` (``arm_preflight`` for any other
    arm); errors name the file and the field."""
    from pathlib import Path

    from afsmc.scenario.files import load_scenario

    scn = load_scenario(path, overrides)
    try:
        check_scenario(scn)
    except UserError as exc:
        raise UserError(f"{Path(path).name}: {exc}") from None
    return scn
