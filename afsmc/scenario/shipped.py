"""The scenario files shipped with the package (the MJCF models: ``afsmc.arm.mjcf``).

They live in ``models/`` and ``scenarios/`` at the top of the source tree and are installed as
the packages ``afsmc._models`` and ``afsmc._scenarios``, so they are found the same way whether
afsmc is installed editable or not, and never relative to the working directory.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = [
    "baseline_scenarios",
    "paper_scenarios",
    "scenario_path",
    "scenarios_dir",
]

PAPER_STEPS = ("step1_smc", "step2_fsmc", "step3_1_afsmc61", "step3_2_afsmc80", "step3_3_shahnazi")
BASELINES = ("smc19", "smc_boundary", "computed_torque", "super_twisting")


def scenarios_dir() -> Path:
    return Path(str(resources.files("afsmc._scenarios")))


def scenario_path(relative: str) -> Path:
    """A shipped scenario, e.g. ``scenario_path("paper/step1_smc.yaml")``."""
    return scenarios_dir() / relative


def paper_scenarios() -> list[Path]:
    """The five paper steps, in the paper's order."""
    return [scenario_path(f"paper/{name}.yaml") for name in PAPER_STEPS]


def baseline_scenarios() -> list[Path]:
    return [scenario_path(f"baselines/{name}.yaml") for name in BASELINES]
