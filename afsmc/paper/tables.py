"""The report's tables, each built from the runs, the validations and ``afsmc.paper.results``.

Measured numbers use one format, ``afsmc.tables.sci`` (three significant digits, scientific);
counts are integers.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence

import numpy as np

from afsmc.check.validate import ValidationReport
from afsmc.paper.analysis import EventResponse, torque_band
from afsmc.paper.results import PAPER_RESULTS
from afsmc.paper.settings import vec
from afsmc.scenario.schema import Scenario
from afsmc.scenario.sources import payload_of
from afsmc.sim.result import RunResult
from afsmc.tables import markdown_table, sci

__all__ = [
    "accuracy",
    "baseline_table",
    "chattering",
    "cost_table",
    "count",
    "error_ratios",
    "paper_error_table",
    "paper_torque_table",
    "payload_events",
    "payload_table",
    "validation_table",
]


def accuracy(m: Mapping[str, float]) -> float:
    """The larger of max |e_x|, max |e_y| after convergence (m); NaN when not computed."""
    x, y = m.get("max_abs_e_x", math.nan), m.get("max_abs_e_y", math.nan)
    return max(x, y) if math.isfinite(x) and math.isfinite(y) else math.nan


def chattering(m: Mapping[str, float]) -> tuple[float, float]:
    """The chattering index (C_1, C_2) per joint after convergence (N m/step)."""
    return m.get("chattering_1", math.nan), m.get("chattering_2", math.nan)


def _ratio(ours: float, paper: float) -> float:
    return ours / paper if math.isfinite(ours) and paper > 0 else math.nan


def error_ratios(m: Mapping[str, Mapping[str, float]]) -> list[tuple[str, float]]:
    """(label, ours / paper) per step and axis, in the table's order."""
    out = []
    for pr in PAPER_RESULTS:
        mm = m[pr.run]
        out.append((f"{pr.controller} e_x", _ratio(mm.get("max_abs_e_x", math.nan), pr.max_e_x)))
        out.append((f"{pr.controller} e_y", _ratio(mm.get("max_abs_e_y", math.nan), pr.max_e_y)))
    return out


def paper_error_table(m: Mapping[str, Mapping[str, float]]) -> str:
    ratios = dict(error_ratios(m))
    rows = []
    for pr in PAPER_RESULTS:
        mm = m[pr.run]
        rows.append([pr.step, pr.controller, pr.run,
                     sci(pr.max_e_x), sci(mm.get("max_abs_e_x", math.nan)),
                     sci(ratios[f"{pr.controller} e_x"]),
                     sci(pr.max_e_y), sci(mm.get("max_abs_e_y", math.nan)),
                     sci(ratios[f"{pr.controller} e_y"])])
    return markdown_table(["step", "controller", "our run", "paper max e_x (m)",
                           "ours max e_x (m)", "ours / paper", "paper max e_y (m)",
                           "ours max e_y (m)", "ours / paper"], rows)


def paper_torque_table(m: Mapping[str, Mapping[str, float]],
                       res: Mapping[str, RunResult]) -> str:
    rows = []
    for pr in PAPER_RESULTS:
        mm = m[pr.run]
        band = torque_band(res[pr.run])
        rows.append([
            pr.step, pr.controller, pr.torques,
            sci(mm.get("max_abs_tau_1_late"), mm.get("max_abs_tau_2_late")),
            " / ".join(f"{sci(lo)}..{sci(hi)}" for lo, hi in band),
            sci(mm.get("max_abs_tau_1"), mm.get("max_abs_tau_2")),
            sci(mm.get("chattering_1"), mm.get("chattering_2")),
            sci(mm.get("hf_power_1"), mm.get("hf_power_2")),
        ])
    return markdown_table(["step", "controller", "paper: torques",
                           "ours: max abs tau after conv. (N m), joint 1 / 2",
                           "ours: tau range after conv. (N m), joint 1 / 2",
                           "ours: max abs tau whole run (N m)",
                           "ours: chattering C_1 / C_2 (N m/step)", "ours: HF power share"], rows)


def baseline_table(names: Sequence[str], m: Mapping[str, Mapping[str, float]],
                   res: Mapping[str, RunResult], scenarios: Mapping[str, Scenario]) -> str:
    rows = [[n, res[n].controller, scenarios[n].description,
             sci(m[n].get("max_abs_e_x"), m[n].get("max_abs_e_y")), sci(m[n].get("rms_e")),
             sci(m[n].get("max_abs_tau_1_late"), m[n].get("max_abs_tau_2_late")),
             sci(*chattering(m[n]))] for n in names]
    return markdown_table(["run", "law", "what it is (scenario description)",
                           "max e_x / e_y after conv. (m)", "rms e after conv. (m)",
                           "max abs tau after conv. (N m)", "chattering C_1 / C_2 (N m/step)"],
                          rows)


EventSpec = tuple[str, float | None, tuple[float, ...] | None, bool]


def count(result: RunResult, key: str) -> int:
    """An integer the run recorded in its info (adapted parameters, fuzzy rules); 0 if none."""
    return int(np.asarray(result.info.get(key, 0)))


def _event_specs(scn: Scenario) -> list[EventSpec]:
    """(kind, mass kg, offset m, update_nominal) of each scenario event, in time order; a
    release names the payload it lets go."""
    held = scn.plant.payload
    out: list[EventSpec] = []
    for ev in sorted(scn.plant.events, key=lambda e: e.t):
        if ev.grasp is not None:
            held = ev.grasp
            grasp = payload_of(ev.grasp)
            out.append(("grasp", grasp.mass, tuple(grasp.offset), ev.update_nominal))
        else:
            was = payload_of(held)
            out.append(("release", None if was is None else was.mass,
                        None if was is None else tuple(was.offset), ev.update_nominal))
            held = None
    return out


def payload_events(names: Sequence[str], scenarios: Mapping[str, Scenario],
                   responses: Mapping[str, list[EventResponse]]):
    """(run, scenario event spec, |offset| m, response) of every payload event, in order."""
    out = []
    for n in names:
        for spec, r in zip(_event_specs(scenarios[n]), responses[n], strict=False):
            offset = spec[2]
            out.append((n, spec, math.hypot(*offset) if offset is not None else math.nan, r))
    return out


def payload_table(names: Sequence[str], res: Mapping[str, RunResult],
                  scenarios: Mapping[str, Scenario],
                  responses: Mapping[str, list[EventResponse]]) -> str:
    rows = []
    for n, spec, move, r in payload_events(names, scenarios, responses):
        kind, mass, offset, update = spec
        what = (f"{kind} {mass:g} kg at offset {vec(list(offset))} m" if offset is not None
                else kind)
        rows.append([n, res[n].controller, sci(r.t), what, "yes" if update else "no",
                     sci(move), sci(r.jump), sci(r.peak), sci(r.recovery), sci(r.window_end),
                     sci(r.final)])
    if not rows:
        return "(no payload event falls within these runs' duration)"
    return markdown_table(["run", "law", "t (s)", "event", "nominal model told",
                           "norm of offset (m)", "jump of norm e (m)",
                           "max norm e until window end (m)", "time to 10 % of that max (s)",
                           "window end: next event or run end (s)",
                           "max norm e over the window's last 0.5 s (m)"], rows)


def _unit(detail: str) -> str:
    found = re.findall(r"\(([^()]*)\)\s*$", detail)
    return f" ({found[-1]})" if found else ""


def validation_table(validations: Mapping[str, ValidationReport]) -> tuple[str, list[str]]:
    """The table (one column per check, "p99 / max" where the check has a p99; a check that did
    not run shows "n/a" or "skipped") and a legend from the checks' own descriptions."""
    names: list[str] = []
    detail: dict[str, str] = {}
    for v in validations.values():
        for c in v.checks:
            if c.name not in names:
                names.append(c.name)
            if c.detail and not detail.get(c.name):
                detail[c.name] = c.detail
    has_p99 = {n: any(c.p99 is not None for v in validations.values() for c in v.checks
                      if c.name == n) for n in names}
    rows = []
    for run, v in validations.items():
        by = {c.name: c for c in v.checks}
        cells = []
        for n in names:
            check = by.get(n)
            if check is None:
                cells.append("absent")
            elif not check.ran:
                cells.append(check.not_run)
            else:
                cells.append(sci(check.p99, check.value) if has_p99[n] else sci(check.value))
        why = [f"{c.name} {c.not_run}: {c.why}" for c in v.checks if not c.ran]
        rows.append([run, *cells, "; ".join([*v.notes, *why]) or "-", v.verdict])
    header = ["run", *(f"{n}{' p99 / max' if has_p99[n] else ''}{_unit(detail.get(n, ''))}"
                       for n in names), "notes", "verdict"]
    legend = [f"- {n}: {detail.get(n) or '(no description)'}" for n in names]
    return markdown_table(header, rows), legend


def cost_table(names: Sequence[str], cost: Mapping[str, float],
               res: Mapping[str, RunResult]) -> str:
    rows = [[n, res[n].controller, sci(cost[n]), count(res[n], "adaptive_parameters"),
             count(res[n], "fuzzy_rules")] for n in names]
    return markdown_table(["run", "law", "us per call (Python)", "adapted parameters",
                           "fuzzy rules per axis"], rows)
