"""A law that is not the paper's against each reference law, in every condition the studies ran.

The reference laws are the paper's laws among those studied. In each condition (paper and
tuned gains on the held-out arms, each control period, each battery level) both laws have
their metrics (``afsmc.paper.claims.LawMetrics``: error, chattering, peak torque) or failed.
"Beats" is about tracking: a lower error, or an ok run where the reference failed; a condition
where the law itself failed is one it does not win.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from afsmc.paper.claims import Condition, LawMetrics
from afsmc.study.shared import PAPER_LAWS
from afsmc.tables import fmt, markdown_table

__all__ = ["Versus", "beats", "versus", "versus_table"]


@dataclass(frozen=True)
class Versus:
    law: str
    reference: str
    wins: int  # conditions the law beats the reference in
    conditions: int  # conditions where both were run


def beats(mine: LawMetrics | None, ref: LawMetrics | None) -> bool:
    """Does a law with metrics ``mine`` track better than the reference's ``ref``?"""
    if mine is None:
        return False
    return ref is None or mine.error < ref.error


def _studied(conditions: Sequence[Condition]) -> list[str]:
    return list(dict.fromkeys(law for c in conditions for law in c.laws))


def versus(conditions: Sequence[Condition]) -> list[Versus]:
    """Every (law not the paper's, reference law) pair and its "beats in n of m"."""
    laws = _studied(conditions)
    out = []
    for law in (x for x in laws if x not in PAPER_LAWS):
        for ref in (x for x in laws if x in PAPER_LAWS):
            both = [c for c in conditions if law in c.laws and ref in c.laws]
            out.append(Versus(law, ref, sum(beats(c.laws[law], c.laws[ref]) for c in both),
                              len(both)))
    return out


def _cell(m: LawMetrics | None, attr: str) -> str:
    return "failed" if m is None else fmt(float(getattr(m, attr)))


def versus_table(conditions: Sequence[Condition], law: str, ref: str) -> str:
    """Markdown: one row per condition, the law's and the reference's three numbers."""
    rows = []
    for c in conditions:
        if law not in c.laws or ref not in c.laws:
            continue
        a, b = c.laws[law], c.laws[ref]
        rows.append([c.group, c.name,
                     *(f"{_cell(a, k)} / {_cell(b, k)}"
                       for k in ("error", "chattering", "peak_torque")),
                     "yes" if beats(a, b) else "no"])
    return markdown_table(["condition", "setting", f"error (m): {law} / {ref}",
                           "chattering (N m/step)", "peak |tau| (N m)", f"beats {ref}"],
                          rows)
