"""The report's section of ``afsmc study match``: the closest reading, its table beside the
paper's, the gap it closes, the held-out score, the choices that matter and the claims under it.

Every number comes from the ``MatchStudy``; the sentences that judge (reproduces or not, the
fit predicts the held-out cells or not) are decided by comparisons made here, in code.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

from afsmc.paper.choices import CHOICES, param_name, readings
from afsmc.paper.claims import CLAIMS, judge
from afsmc.study.match import (
    CELLS,
    FACTOR,
    FIT_CELLS,
    HELD_OUT,
    PAPER_CELL,
    MatchStudy,
    distance,
    worst_ratio,
)
from afsmc.study.shared import PAPER_STEP
from afsmc.tables import fmt, markdown_table

__all__ = ["match_lines", "match_section"]

LAW_OF_STEP = {step: law for law, step in PAPER_STEP.items()}


def _value(v: object) -> str:
    return fmt(v) if isinstance(v, float) else str(v)


def match_lines(m: MatchStudy) -> list[str]:
    """The section's sentences of numbers (also printed by the command)."""
    today, best = m.ours[m.reading], m.ours[m.best]
    d0, d1 = distance(today, CELLS), distance(best, CELLS)
    h0, h1 = distance(today, HELD_OUT), distance(best, HELD_OUT)
    closed = 1.0 - d1 / d0 if d0 > 0 else 0.0
    worst = worst_ratio(best)
    f0, f1 = distance(today, FIT_CELLS), distance(best, FIT_CELLS)
    carried = (h0 - h1) / (f0 - f1) if f0 > f1 else 0.0
    lines = [
        f"closest reading: trial {m.best} of {len(m.trials)}; distance to the paper's table "
        f"(mean |log10(ours / paper)| over the {len(CELLS)} cells) {d1:.3g} against "
        f"{d0:.3g} for our reading: it closes {100 * closed:.0f} % of today's gap "
        f"(a typical cell off by a factor {10 ** d1:.3g} instead of {10 ** d0:.3g})",
        f"fitted on {len(FIT_CELLS)} cells: {f1:.3g} against {f0:.3g} for ours; on the "
        f"{len(HELD_OUT)} held-out cells {h1:.3g} against {h0:.3g}: "
        + ("the search found no reading closer than ours on the fitted cells"
           if m.best == m.reading else
           f"the held-out cells gain {100 * carried:.0f} % of what the fitted cells gain, so "
           + ("the fitted reading predicts the rest of the table" if carried >= 0.5 else
              "the fit is mostly particular to the cells it was fitted on: it does not "
              "predict the rest of the table")),
        f"best held-out distance of any reading tried {min(t['held_out'] for t in m.trials):.3g}"
        f", best over all cells {min(t['all'] for t in m.trials):.3g} (the search never saw "
        "the held-out cells)",
    ]
    if m.within == 0:
        lines.append(f"no reading tried within the declared ranges reproduces the paper's table "
                     f"within a factor of {FACTOR:g} per cell: of {len(m.trials)} readings, "
                     f"none; the closest is off by a factor {worst:.3g} in its worst cell, and "
                     f"the best worst cell of any reading is a factor "
                     f"{min(t['worst_ratio'] for t in m.trials):.3g}")
    else:
        lines.append(f"{m.within} of {len(m.trials)} readings reproduce every cell within a "
                     f"factor of {FACTOR:g}; the closest on the fitted cells is off by at most "
                     f"a factor {worst:.3g}")
    return lines


def match_section(m: MatchStudy, out: Path, add: Callable[[str], None]) -> None:
    today, best = m.ours[m.reading], m.ours[m.best]
    add("## Can any reading reproduce the paper's table? (`afsmc study match`)")
    add("")
    add("Every open choice of docs/paper.md section 8 (one declaration: afsmc/paper/"
        "choices.py) searched within its range by seeded TPE, every value the paper states "
        "fixed, the shared choices one value for the five steps. The search minimises the "
        f"distance over {len(FIT_CELLS)} cells (" + ", ".join(
            f"e_{a} of step {s}" for s, a in FIT_CELLS) + "); the other "
        f"{len(HELD_OUT)} are held out. Trial 0 is our reading.")
    add("")
    for line in match_lines(m):
        add(f"- {line}")
    add("")
    rows = []
    for cell in CELLS:
        paper = PAPER_CELL[cell]
        rows.append([cell[0], LAW_OF_STEP[cell[0]], f"e_{cell[1]}", fmt(paper),
                     fmt(today[cell]), fmt(today[cell] / paper), fmt(best[cell]),
                     fmt(best[cell] / paper), "fit" if cell in FIT_CELLS else "held out"])
    add(markdown_table(["step", "law", "cell", "paper (m)", "ours (m)", "ours / paper",
                        "closest (m)", "closest / paper", "used as"], rows))
    add("")
    add("The closest reading beside ours (its scenarios: " + ", ".join(
        f"`{p.relative_to(out).as_posix()}`" for p in m.files if p.suffix == ".yaml") + "):")
    add("")
    ours, found = readings(), m.values[m.best]
    imp = m.importances or {}
    choice_rows = []
    for c in CHOICES:
        if not c.searched:
            continue
        for law in c.laws or (None,):
            name = param_name(c, law)
            choice_rows.append([name, c.what, _value(ours[name]), _value(found[name]),
                                c.range_text(), fmt(imp[name]) if name in imp else "-"])
    choice_rows.sort(key=lambda r: -imp.get(r[0], -math.inf))
    add(markdown_table(["choice", "what", "our reading", "closest", "range", "importance"],
                       choice_rows))
    add("")
    add("Importance: optuna's PED-ANOVA over the trials (how differently the best tenth of "
        "the readings uses a choice's range; the importances sum to 1)"
        + ("." if m.importances else ": too few trials to compute it."))
    add("")
    add("The paper's claims under each reading (the same judges as above):")
    add("")
    add(markdown_table(["reading", *(cl.text for cl in CLAIMS)],
                       [[c.name, *(f"{judge(cl, c).status}: {judge(cl, c).detail}"
                                   for cl in CLAIMS)] for c in m.conditions]))
    add("")
