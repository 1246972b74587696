"""The numbers the paper reports (section 7; shared/paper/NOTES.md), in one table.

Max tip error "after convergence" in metres (steps 3-x are printed "Rad": metres), and what the
paper says of the torques. Used by the reproduction report and nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["PAPER_RESULTS", "STEP_SCENARIOS", "PaperResult"]


@dataclass(frozen=True)
class PaperResult:
    step: str
    controller: str
    max_e_x: float  # m
    max_e_y: float  # m
    torques: str
    tau1_max: float | None = None  # N m, where the paper gives a number
    tau2_max: float | None = None


PAPER_RESULTS = (
    PaperResult("1", "SMC (36)", 5.13e-5, 3.83e-4,
                "chattering, 1814..3406 Nm (joint 1), 6..1249 Nm (joint 2)", 3406.0, 1249.0),
    PaperResult("2", "FSMC", 14e-6, 43e-6, "smooth, max 97.87 Nm and 19.2 Nm", 97.87, 19.2),
    PaperResult("3-1", "AFSMC (61)", 4.31e-6, 8.03e-6, "smooth, smaller than FSMC"),
    PaperResult("3-2", "AFSMC (80), 5 rules", 3.92e-6, 7.31e-6, "smooth, smaller than (61)"),
    PaperResult("3-3", "Shahnazi [38]", 7.82e-6, 8.39e-6, "larger than (80)"),
)

#: paper step -> shipped scenario
STEP_SCENARIOS = {
    "1": "paper/step1_smc.yaml",
    "2": "paper/step2_fsmc.yaml",
    "3-1": "paper/step3_1_afsmc61.yaml",
    "3-2": "paper/step3_2_afsmc80.yaml",
    "3-3": "paper/step3_3_shahnazi.yaml",
}
