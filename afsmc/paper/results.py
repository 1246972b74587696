"""What the paper states, as data: Table 1, Table 2, its disturbance, its results and its claims.

The report compares our scenarios and runs with these values and nothing else, so each sentence
about "the paper's value" has one source. Where the paper misprints a value, the corrected
reading is stored and docs/paper.md says why (Table 1's L2_hat, printed in kg, is 0.9 m; the
errors of step 3, printed "Rad", are metres).
"""

from __future__ import annotations

from dataclasses import dataclass

from afsmc.arm.params import TABLE1_NOMINAL, TABLE1_TRUE
from afsmc.scenario.shipped import PAPER_STEPS

__all__ = [
    "PAPER_CLAIMS",
    "PAPER_DISTURBANCE",
    "PAPER_RESULTS",
    "PAPER_TORQUE_CLAIMS",
    "STEP_SCENARIOS",
    "TABLE1_NOMINAL",
    "TABLE1_TRUE",
    "TABLE2",
    "PaperClaim",
    "PaperResult",
]

# Table 1 (true and hat columns) has its home in the arm layer: afsmc.arm.params.
#: Table 2: the gains of controller (36): K (N), lambda (1/s), beta (N s/m)
TABLE2 = {"K": (170.0, 150.0), "lam": (35.0, 70.0), "beta": ((80.0, 0.0), (0.0, 80.0))}
#: Table 1 / eq. (89): T_dX = T_dY = 5 sin(t) N
PAPER_DISTURBANCE = {"amplitude": (5.0, 5.0), "omega": 1.0}


@dataclass(frozen=True)
class PaperResult:
    """One step of section 7: max tip error after convergence (m) and what is said of torques.

    ``tau_band``: the chattering band (N m) per joint (low, high) where the paper gives one;
    ``tau_max``: the peak torque (N m) per joint where it gives one.
    """

    step: str
    run: str  # our run of this step in the reproduction
    controller: str
    max_e_x: float  # m
    max_e_y: float  # m
    torques: str
    tau_band: tuple[tuple[float, float], tuple[float, float]] | None = None
    tau_max: tuple[float, float] | None = None


PAPER_RESULTS = (
    PaperResult("1", "step1", "SMC (36)", 5.13e-5, 3.83e-4,
                "chattering, 1814..3406 Nm (joint 1), 6..1249 Nm (joint 2)",
                tau_band=((1814.0, 3406.0), (6.0, 1249.0))),
    PaperResult("2", "step2", "FSMC", 14e-6, 43e-6, "smooth, max 97.87 Nm and 19.2 Nm",
                tau_max=(97.87, 19.2)),
    PaperResult("3-1", "step3-1", "AFSMC (61)", 4.31e-6, 8.03e-6, "smooth, smaller than FSMC"),
    PaperResult("3-2", "step3-2", "AFSMC (80), 5 rules", 3.92e-6, 7.31e-6,
                "smooth, smaller than (61)"),
    PaperResult("3-3", "step3-3", "Shahnazi [38]", 7.82e-6, 8.39e-6, "larger than (80)"),
)


@dataclass(frozen=True)
class PaperClaim:
    """A claim of section 7 that one run beats another: ``better`` tracks more precisely than
    ``worse`` (accuracy), or chatters less (``kind="chattering"``)."""

    text: str
    better: str
    worse: str
    kind: str = "accuracy"  # "accuracy" | "chattering"


PAPER_CLAIMS = (
    PaperClaim("FSMC tracks more precisely than SMC (Fig. 6 vs 4)", "step2", "step1"),
    PaperClaim("AFSMC (61) tracks more precisely than FSMC (Fig. 8 vs 6)", "step3-1", "step2"),
    PaperClaim("AFSMC (80) tracks more precisely than AFSMC (61) (Fig. 12 vs 8)",
               "step3-2", "step3-1"),
    PaperClaim("AFSMC (80) tracks more precisely than Shahnazi [38] (Fig. 15 vs 12)",
               "step3-2", "step3-3"),
    PaperClaim("FSMC removes SMC's chattering (Figs. 5, 7)", "step2", "step1", "chattering"),
    PaperClaim("AFSMC (61) does not chatter (Fig. 9)", "step3-1", "step1", "chattering"),
    PaperClaim("AFSMC (80) does not chatter (Fig. 13)", "step3-2", "step1", "chattering"),
)

#: section 7's torque claims: (text, run whose torques are said smaller, run compared with)
PAPER_TORQUE_CLAIMS = (
    ("AFSMC (61)'s torques are smaller than FSMC's (Fig. 9)", "step3-1", "step2"),
    ("AFSMC (80)'s torques are smaller than AFSMC (61)'s most of the time (Fig. 13)",
     "step3-2", "step3-1"),
    ("AFSMC (80)'s torques are smaller than Shahnazi [38]'s most of the time (Fig. 16)",
     "step3-2", "step3-3"),
)

#: paper step -> shipped scenario (from the one table, afsmc.scenario.shipped.PAPER_STEPS)
STEP_SCENARIOS = {step: relative for step, (_, relative) in PAPER_STEPS.items()}
