"""``afsmc study dt``: each paper law at control periods from 1 ms down to 10 us.

The paper scenario of each law, with the control period dt (= the physics step: one RK4 step
per control period, zero-order hold) varied. Writes dt.csv (one row per law and period) and
dt.png (log-log error against period, the paper's values as dashed lines), and says for each
paper law the largest period at which both axes are within the paper's errors, or "not
reached" (a law that is not the paper's has no paper value to reach).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.paper.claims import Condition
from afsmc.study.runner import (
    PAPER_LAWS,
    StudyRunner,
    late_torque_of,
    law_metrics,
    law_raw,
    paper_error,
    write_csv,
)

__all__ = ["DT_COLUMNS", "DtConfig", "DtStudy", "reached_period", "run_dt"]

DT_COLUMNS = ("law", "control_period", "status", "max_abs_e_x", "max_abs_e_y", "chattering",
              "max_abs_tau", "max_abs_tau_late", "wall_s", "message")


@dataclass(frozen=True)
class DtConfig:
    """Control periods (s), run duration (s; errors after its first half), laws and the base
    scenario (None: the paper's; ``runner.law_raw``)."""

    periods: tuple[float, ...] = (1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
    duration: float = 4.0
    laws: tuple[str, ...] = PAPER_LAWS
    scenario: str | None = None


QUICK_DT = DtConfig(periods=(1e-3, 5e-4, 2e-4, 1e-4), duration=1.5)


@dataclass
class DtStudy:
    rows: list[dict[str, Any]]
    reached: dict[str, float | None]  # paper law -> largest period within the paper's error
    conditions: list[Condition]
    files: list[Path]


def reached_period(rows: list[dict[str, Any]], paper: tuple[float, float]) -> float | None:
    """The largest control period whose run is ok with max |e_x|, |e_y| <= the paper's."""
    within = [r["control_period"] for r in rows if r.get("status") == "ok"
              and r["max_abs_e_x"] <= paper[0] and r["max_abs_e_y"] <= paper[1]]
    return max(within) if within else None


def run_dt(runner: StudyRunner, out: Path, cfg: DtConfig = DtConfig()) -> DtStudy:
    items = [({"law": law, "control_period": dt},
              law_raw(law, cfg.scenario, duration=cfg.duration, dt=dt,
                      **{"plant.substeps": 1}))
             for law in cfg.laws for dt in cfg.periods]
    runner.say(f"study dt: {len(items)} runs ({len(cfg.laws)} laws x {len(cfg.periods)} "
               f"periods, {cfg.duration:g} s each)")
    rows = runner.run(items, label="dt")
    for r in rows:
        r["max_abs_tau_late"] = late_torque_of(r)
    reached = {law: reached_period([r for r in rows if r["law"] == law], paper)
               for law in cfg.laws if (paper := paper_error(law)) is not None}
    conditions = [Condition("control period", f"{dt * 1e3:g} ms",
                            {law: law_metrics([r for r in rows if r["law"] == law
                                               and r["control_period"] == dt])
                             for law in cfg.laws})
                  for dt in cfg.periods]
    files = [write_csv(out / "dt.csv", rows, DT_COLUMNS), _figure(rows, cfg, out / "dt.png")]
    return DtStudy(rows, reached, conditions, files)


def _figure(rows: list[dict[str, Any]], cfg: DtConfig, path: Path) -> Path:
    from afsmc.view.plots import plt, save

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, axis, key in zip(axes, "xy", ("max_abs_e_x", "max_abs_e_y"), strict=True):
        for i, law in enumerate(cfg.laws):
            pts = [(r["control_period"], r[key]) for r in rows if r["law"] == law
                   and r.get("status") == "ok" and math.isfinite(r.get(key, math.nan))]
            c = colours[i % len(colours)]
            if pts:
                ax.loglog([p[0] * 1e3 for p in pts], [p[1] for p in pts], "o-", color=c,
                          label=law)
            if (paper := paper_error(law)) is not None:
                ax.axhline(paper["xy".index(axis)], color=c, ls="--", lw=0.9)
        ax.set_xlabel("control period (ms)")
        ax.set_title(f"max |e_{axis}| after convergence (dashed: the paper's)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("m")
    axes[0].legend(fontsize=8)
    return save(fig, path)
