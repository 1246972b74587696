"""The record of one reproduction: its scenarios, logged runs, validations, costs and figures.

``reproduce`` fills it; ``report.write_report`` reads it (plain data, so neither imports the
other).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from afsmc.check.validate import ValidationReport
from afsmc.log.logged_run import LoggedRun
from afsmc.scenario.schema import Scenario

__all__ = ["GROUPS", "Reproduction"]

#: the roles a run can have in the report
GROUPS = ("paper", "baselines", "payload")


@dataclass
class Reproduction:
    """``groups`` maps each of GROUPS to run names; a run not named in it is a baseline, unless
    it is one of the paper's steps (``afsmc.paper.results``) or its plant changes payload."""

    out: Path
    scenarios: dict[str, Scenario] = field(default_factory=dict)
    runs: dict[str, LoggedRun] = field(default_factory=dict)
    validations: dict[str, ValidationReport] = field(default_factory=dict)
    cost_us: dict[str, float] = field(default_factory=dict)
    #: per run, (median - min) / min of the timing rounds behind ``cost_us`` (the noise)
    cost_spread: dict[str, float] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)
    groups: dict[str, list[str]] = field(default_factory=dict)
    seconds: float = 0.0

    def run_groups(self) -> dict[str, list[str]]:
        """Every run of the record in exactly one of GROUPS, in the record's order."""
        from afsmc.paper.results import PAPER_RESULTS

        steps = {pr.run for pr in PAPER_RESULTS}
        named = {run: g for g, runs in self.groups.items() for run in runs}
        out: dict[str, list[str]] = {g: [] for g in GROUPS}
        for run, scn in self.scenarios.items():
            if run in named:
                group = named[run]
            elif run in steps:
                group = "paper"
            elif scn.plant.events or scn.plant.payload is not None:
                group = "payload"
            else:
                group = "baselines"
            out[group].append(run)
        return out
