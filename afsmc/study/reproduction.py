"""The record of one reproduction: its scenarios, logged runs, validations, costs and figures.

``reproduce`` fills it; ``report.write_report`` reads it (plain data, so neither imports the
other).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from afsmc.check.validate import ValidationReport
from afsmc.scenario.schema import Scenario
from afsmc.study.logged_run import LoggedRun

__all__ = ["Reproduction"]


@dataclass
class Reproduction:
    out: Path
    scenarios: dict[str, Scenario] = field(default_factory=dict)
    runs: dict[str, LoggedRun] = field(default_factory=dict)
    validations: dict[str, ValidationReport] = field(default_factory=dict)
    cost_us: dict[str, float] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)
    seconds: float = 0.0
