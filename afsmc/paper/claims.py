"""The paper's claims as tests on measured numbers, one verdict per condition.

A condition (paper gains, tuned gains, one control period, one battery level) gives each law a
``LawMetrics``: its error (the larger of max |e_x|, max |e_y| after convergence, m), chattering
index (mean |Delta tau| per control step after convergence, the larger of the two joints'
C_j of afsmc.metrics, N m),
and peak torque after convergence (max |tau_i|, N m). A law whose run failed has no metrics
(None). On an arm from an MJCF (``afsmc study --arm``) a condition's metrics are that arm's
runs', each the largest over its task axes or its joints: the claims are the same tests, judged
on another arm. The claims (section 7 of the paper):

- ``error_order``: error SMC > FSMC > AFSMC (61) > AFSMC (80) (Figs. 4, 6, 8, 12);
- ``afsmc80_beats_shahnazi``: error AFSMC (80) < Shahnazi [38] (Figs. 12, 15);
- ``smc_chatters``: SMC's chattering index is at least ``CHATTER_RATIO`` times that of each
  fuzzy law (FSMC, AFSMC (61), AFSMC (80)) (Figs. 5, 7, 9, 13);
- ``afsmc_smaller_torques``: the peak torques of AFSMC (61) and (80) after convergence are below
  those of SMC and FSMC (the paper: "smaller than FSMC", and SMC's reach 3406 N m).

A verdict is "holds", "does not hold", or "n/a" when a law the claim compares has no
metrics (its run failed): a failed law is not ranked. Counts are "holds in n of m" over the
conditions where the claim could be judged.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import pairwise

__all__ = [
    "CHATTER_RATIO",
    "CLAIMS",
    "Claim",
    "Condition",
    "LawMetrics",
    "Verdict",
    "judge",
    "tally",
]

CHATTER_RATIO = 20.0  # "chatters" vs "does not": a factor 20 in the chattering index
FUZZY_LAWS = ("fsmc", "afsmc61", "afsmc80")


@dataclass(frozen=True)
class LawMetrics:
    """One law's numbers in one condition (SI units; see the module docstring)."""

    error: float
    chattering: float
    peak_torque: float


@dataclass(frozen=True)
class Condition:
    """A setting the claims are judged in: ``group`` (e.g. "control period"), ``name``
    (e.g. "0.1 ms") and each law's metrics (None: the run failed)."""

    group: str
    name: str
    laws: dict[str, LawMetrics | None]


@dataclass(frozen=True)
class Verdict:
    status: str  # "holds" | "does not hold" | "n/a"
    detail: str

    @property
    def judged(self) -> bool:
        return self.status != "n/a"


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def _error_order(m: dict[str, LawMetrics]) -> Verdict:
    chain = ("smc36", "fsmc", "afsmc61", "afsmc80")
    ok = all(m[a].error > m[b].error for a, b in pairwise(chain))
    return Verdict("holds" if ok else "does not hold",
                   ", ".join(f"{law} {_fmt(m[law].error)}" for law in chain) + " m")


def _beats_shahnazi(m: dict[str, LawMetrics]) -> Verdict:
    a, s = m["afsmc80"].error, m["shahnazi"].error
    return Verdict("holds" if a < s else "does not hold",
                   f"afsmc80 {_fmt(a)} m vs shahnazi {_fmt(s)} m")


def _smc_chatters(m: dict[str, LawMetrics]) -> Verdict:
    worst = max(m[law].chattering for law in FUZZY_LAWS)
    smc = m["smc36"].chattering
    ok = smc >= CHATTER_RATIO * worst
    ratio = smc / worst if worst > 0 else float("inf")
    return Verdict("holds" if ok else "does not hold",
                   f"smc {_fmt(smc)} N m/step, {_fmt(ratio)}x the most chattering fuzzy law")


def _smaller_torques(m: dict[str, LawMetrics]) -> Verdict:
    adaptive = max(m["afsmc61"].peak_torque, m["afsmc80"].peak_torque)
    others = min(m["smc36"].peak_torque, m["fsmc"].peak_torque)
    return Verdict("holds" if adaptive < others else "does not hold",
                   f"AFSMC peak {_fmt(adaptive)} N m vs SMC/FSMC {_fmt(others)} N m")


@dataclass(frozen=True)
class Claim:
    key: str
    text: str
    laws: tuple[str, ...]
    test: Callable[[dict[str, LawMetrics]], Verdict]


CLAIMS = (
    Claim("error_order", "error SMC > FSMC > AFSMC (61) > AFSMC (80)",
          ("smc36", "fsmc", "afsmc61", "afsmc80"), _error_order),
    Claim("afsmc80_beats_shahnazi", "AFSMC (80) tracks better than Shahnazi [38]",
          ("afsmc80", "shahnazi"), _beats_shahnazi),
    Claim("smc_chatters", "SMC chatters, the fuzzy laws do not",
          ("smc36", *FUZZY_LAWS), _smc_chatters),
    Claim("afsmc_smaller_torques", "AFSMC needs smaller torques than SMC and FSMC",
          ("smc36", "fsmc", "afsmc61", "afsmc80"), _smaller_torques),
)


def judge(claim: Claim, condition: Condition) -> Verdict:
    """The claim's verdict in one condition; "n/a" when a law it compares has no metrics."""
    missing = [law for law in claim.laws if condition.laws.get(law) is None]
    if missing:
        return Verdict("n/a", f"no metrics for {', '.join(missing)} (not studied, or its run "
                       "failed)")
    return claim.test({law: condition.laws[law] for law in claim.laws})  # type: ignore[misc]


def tally(verdicts: Sequence[Verdict]) -> tuple[int, int, int]:
    """(holds, judged, not judged) over a claim's verdicts."""
    judged = [v for v in verdicts if v.judged]
    return sum(v.status == "holds" for v in judged), len(judged), len(verdicts) - len(judged)
