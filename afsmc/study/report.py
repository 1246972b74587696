"""reports/study/report.md: each paper claim's verdict in every condition the studies measured.

Every number in the report is computed from the studies' rows; nothing is typed in. A study on
an arm from an MJCF (``--arm``) judges the claims on that arm's runs, and the report says so.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from afsmc.paper.claims import CHATTER_RATIO, CLAIMS, Condition, judge, tally
from afsmc.study.battery import EFFECTS, TRACKS_WITHIN, BatteryStudy, level_label
from afsmc.study.dt import DtStudy
from afsmc.study.match import MatchStudy
from afsmc.study.match_report import match_section
from afsmc.study.shared import error_of, paper_error
from afsmc.study.tune import CHATTER_LIMIT, TORQUE_LIMIT, TuneStudy, base_gains, draws_file
from afsmc.study.versus import versus, versus_table
from afsmc.tables import fmt, markdown_table

__all__ = ["StudyResults", "count_table", "verdict_table", "write_report"]

SHORT = {"holds": "holds", "does not hold": "**no**", "n/a": "n/a"}


@dataclass
class StudyResults:
    """What ``afsmc study all`` measured (a study not run is None)."""

    command: str
    seconds: float = 0.0
    dt: DtStudy | None = None
    tune: TuneStudy | None = None
    battery: BatteryStudy | None = None
    match: MatchStudy | None = None
    notes: list[str] = field(default_factory=list)
    arm: str | None = None  # the arm from an MJCF studied (None: the paper's two-link arm)

    @property
    def conditions(self) -> list[Condition]:
        out: list[Condition] = []
        for study in (self.tune, self.dt, self.battery, self.match):
            if study is not None:
                out += study.conditions
        return out


def verdict_table(conditions: Sequence[Condition]) -> str:
    """Markdown: one row per condition, one column per claim."""
    rows = [[c.group, c.name, *(SHORT[judge(cl, c).status] for cl in CLAIMS)]
            for c in conditions]
    return markdown_table(["condition", "setting", *(cl.text for cl in CLAIMS)], rows)


def count_table(conditions: Sequence[Condition]) -> str:
    """Markdown: for each claim, "holds in n of m" per condition group and overall."""
    groups = list(dict.fromkeys(c.group for c in conditions))
    rows = []
    for cl in CLAIMS:
        cells = []
        for g in [*groups, None]:
            verdicts = [judge(cl, c) for c in conditions if g is None or c.group == g]
            holds, judged, skipped = tally(verdicts)
            cells.append(f"{holds} of {judged}" + (f" ({skipped} n/a)" if skipped else ""))
        rows.append([cl.text, *cells])
    return markdown_table(["claim", *groups, "all conditions"], rows)


def _rel(path: Path, root: Path) -> str:
    return os.path.relpath(path, root)


def write_report(res: StudyResults, out: Path) -> Path:
    lines: list[str] = []
    add = lines.append
    conditions = res.conditions
    on = f" on {res.arm}" if res.arm else ""
    add(f"# Do the paper's claims hold{on}? Studies of sampling, tuning and unmodelled effects")
    add("")
    add(f"Written by `{res.command}` in {res.seconds:.0f} s. Every number below is computed "
        "from the runs of this invocation.")
    add("")
    for note in res.notes:
        add(f"- {note}")
    add("")
    add("## Verdicts")
    add("")
    add(_measures(res.arm) + "\"SMC chatters\" means SMC's chattering index "
        f"is at least {CHATTER_RATIO:g} times that of each of FSMC, AFSMC (61), AFSMC (80). "
        "\"Smaller torques\": the peak torques of both AFSMC laws below those of SMC and FSMC. "
        "A claim is n/a in a condition where a law it compares failed its run (a failed law "
        "is not ranked) or was not studied. Over a set of arms a law's number is its worst. "
        "The claims are judged on the paper's laws only.")
    add("")
    add(count_table(conditions))
    add("")
    add(verdict_table(conditions))
    add("")
    _versus_section(conditions, add, res.arm)
    if res.dt is not None:
        _dt_section(res.dt, out, add)
    if res.tune is not None:
        _tune_section(res.tune, out, add)
    if res.battery is not None:
        _battery_section(res.battery, out, add)
    if res.match is not None:
        match_section(res.match, out, add)
    path = out / "report.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _measures(arm: str | None) -> str:
    """What a law's error, chattering and peak torque are, on the arm studied."""
    if arm is None:
        return ("Each claim is judged on the laws' numbers in each condition: error = the "
                "larger of max |e_x|, max |e_y| after convergence (the second half of each "
                "run); chattering = mean |Delta tau| per control step after convergence, the "
                "larger of the two joints' C_j; peak torque = max |tau_i| after convergence. ")
    return (f"Each claim is judged on the laws' numbers on {arm}, the arm every run of these "
            "studies drives (not the paper's two-link arm), in each condition: error = the "
            "largest of max |e_i| over its task axes after convergence (the second half of "
            "each run); chattering = mean |Delta tau| per control step after convergence, the "
            "largest of its joints' C_j; peak torque = max |tau_i| over its joints after "
            "convergence. ")


def _versus_section(conditions: Sequence[Condition], add, arm: str | None) -> None:
    pairs = versus(conditions)
    if not pairs:
        return
    add("## Your laws against the paper's")
    add("")
    add("Each law that is not the paper's against each paper law studied, in every condition: "
        f"error, chattering and peak torque as above (\"{base_gains(arm)} gains\": each law's "
        + ("gains of the base scenario, its Spec's defaults for a law not the paper's"
           if arm is None else "gains of the base scenario, the file's for its own law and "
           "the arm Spec's defaults for every other")
        + "; \"tuned gains\": tuned on the same budget and cost), and whether it tracks "
        "better (a lower error, or ok where the reference failed).")
    add("")
    for v in pairs:
        add(f"### {v.law} against {v.reference}: beats {v.reference} in {v.wins} of "
            f"{v.conditions} conditions")
        add("")
        add(versus_table(conditions, v.law, v.reference))
        add("")


def _dt_section(dt: DtStudy, out: Path, add) -> None:
    laws = list(dict.fromkeys(r["law"] for r in dt.rows))
    periods = sorted({r["control_period"] for r in dt.rows}, reverse=True)
    add("## Sampling: error against the control period (`afsmc study dt`)")
    add("")
    if dt.arm is None:
        add("The paper scenario of each law with the control period (= the physics step) "
            "varied. Largest error after convergence (m) per period, and the largest period at "
            "which both axes are within the paper's errors:")
    else:
        add(f"The base scenario of each law on {dt.arm} with the control period (= the time "
            "step of its MuJoCo model) varied. Largest error after convergence (m) per period "
            "(the paper's errors are its two-link arm's: not compared here):")
    add("")
    rows = []
    for law in laws:
        by_dt = {r["control_period"]: r for r in dt.rows if r["law"] == law}
        cells = [fmt(error_of(by_dt[p])) if by_dt[p].get("status") == "ok"
                 else by_dt[p].get("status", "?") for p in periods]
        if dt.arm is not None:
            rows.append([law, *cells])
            continue
        paper = paper_error(law)
        reach = dt.reached.get(law)
        rows.append([law, *cells, "-" if paper is None else f"{fmt(paper[0])} / {fmt(paper[1])}",
                     "-" if paper is None else "not reached" if reach is None
                     else f"{reach * 1e3:g} ms"])
    paper_columns = ["paper e_x / e_y", "reaches the paper at"] if dt.arm is None else []
    add(markdown_table(["law", *(f"{p * 1e3:g} ms" for p in periods), *paper_columns], rows))
    add("")
    add(f"![error against control period]({_rel(dt.files[1], out)})")
    add("")


def _tune_section(tune: TuneStudy, out: Path, add) -> None:
    add("## Tuning: every law on the same budget (`afsmc study tune`)")
    add("")
    if tune.arm is None:
        drawn = ("a set of arms (nominal parameters within +-20 % of the truth, an unknown "
                 "payload of 0-2 kg, drawn as in scenarios/sweeps/robustness.yaml)")
    else:
        drawn = (f"a set of variants of {tune.arm} (the controller's model and the payload "
                 f"drawn as in scenarios/sweeps/{draws_file(True).name}: {_draws(True)})")
    add(f"Cost = the worst max error after convergence over {drawn}, if the chattering index "
        f"stays <= {CHATTER_LIMIT:g} N m/step and the peak torque <= {TORQUE_LIMIT:g} N m; 1 + "
        "the relative violation otherwise; 100 + failures if a run failed. Held-out arms, "
        f"{base_gains(tune.arm)} and tuned gains:")
    add("")
    add(markdown_table(["law", "gains", "cost", "worst error (m)", "chattering (N m/step)",
                        "peak |tau| (N m)", "failed runs"],
                       [[r["law"], r["gains"], r["cost"], r["worst_error"], r["chattering"],
                         r["max_abs_tau"], r["failed"]] for r in tune.rows]))
    add("")
    add("The tuned gains are scenario files: " + ", ".join(
        f"`{_rel(p, out)}`" for p in tune.files if p.suffix == ".yaml") + ".")
    add("")
    add(f"![held-out cost, {base_gains(tune.arm)} and tuned gains]({_rel(tune.files[-1], out)})")
    add("")


def _draws(arm: bool) -> str:
    """The tuning's draws, from the sweep file they are drawn from."""
    from afsmc.sweep.file import load_sweep

    spec, _ = load_sweep(draws_file(arm))
    return ", ".join(f"{key} {next(f'{k} {v}' for k, v in d.model_dump().items() if v)}"
                     for key, d in spec.random.items())


def _battery_section(bat: BatteryStudy, out: Path, add) -> None:
    laws = list(dict.fromkeys(r["law"] for r in bat.rows))
    effects = bat.effects
    add("## Unmodelled effects (`afsmc study battery`)")
    add("")
    add(f"The most severe level up to which every level still tracks within "
        f"{TRACKS_WITHIN * 1e3:g} mm after convergence (\"none\": not even the mildest):")
    add("")
    add(markdown_table(["law", *(e.name for e in effects)],
                       [[law, *(level_label(bat.rows, e.name, bat.up_to[(law, e.name)])
                                for e in effects)] for law in laws]))
    add("")
    add(markdown_table(["effect", "unit", "levels", "what"],
                       [[e.name, e.unit or "-", ", ".join(
                           sorted({str(r["level"]) for r in bat.rows if r["effect"] == e.name},
                                  key=lambda v: next(r["severity"] for r in bat.rows
                                                     if str(r["level"]) == v
                                                     and r["effect"] == e.name))),
                         e.what if bat.arm is None else e.what_on_arm or e.what]
                        for e in effects]))
    add("")
    skipped = [e for e in EFFECTS if e not in effects]
    if skipped:
        add(f"Not run on {bat.arm}: they have no meaning on an arm from an MJCF:")
        add("")
        add(markdown_table(["effect", "on the paper's arm", "why not here"],
                           [[e.name, e.what, e.not_on_arm] for e in skipped]))
        add("")
    add(f"![battery heat map]({_rel(bat.files[1], out)})")
    add("")
