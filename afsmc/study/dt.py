"""``afsmc study dt``: each paper law at control periods from 1 ms down to 10 us.

The paper scenario of each law, with the control period dt (= the physics step: one RK4 step
per control period, zero-order hold) varied. Writes dt.csv (one row per law and period) and
dt.png (log-log error against period, the paper's values as dashed lines), and says for each
paper law the largest period at which both axes are within the paper's errors, or "not
reached" (a law that is not the paper's has no paper value to reach). On an arm from an MJCF
(``--arm``) dt is the time step of its MuJoCo model, dt.csv has max |e_z| for a spatial arm, and
nothing is compared with the paper's errors, which are its two-link arm's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.paper.claims import Condition
from afsmc.study.shared import (
    PAPER_LAWS,
    StudyRunner,
    arm_of,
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
    arm: str | None = None  # an arm from an MJCF (None: the paper's two-link arm)


def reached_period(rows: list[dict[str, Any]], paper: tuple[float, float]) -> float | None:
    """The largest control period whose run is ok with max |e_x|, |e_y| <= the paper's."""
    within = [r["control_period"] for r in rows if r.get("status") == "ok"
              and r["max_abs_e_x"] <= paper[0] and r["max_abs_e_y"] <= paper[1]]
    return max(within) if within else None


def run_dt(runner: StudyRunner, out: Path, cfg: DtConfig = DtConfig()) -> DtStudy:
    arm = arm_of(cfg.scenario)
    physics = {} if arm else {"plant.substeps": 1}  # an arm: dt is its model's time step
    items = [({"law": law, "control_period": dt},
              law_raw(law, cfg.scenario, duration=cfg.duration, dt=dt, **physics))
             for law in cfg.laws for dt in cfg.periods]
    runner.say(f"study dt: {len(items)} runs ({len(cfg.laws)} laws x {len(cfg.periods)} "
               f"periods, {cfg.duration:g} s each)")
    rows = runner.run(items, label="dt")
    for r in rows:
        r["max_abs_tau_late"] = late_torque_of(r)
    reached = {law: reached_period([r for r in rows if r["law"] == law], paper)
               for law in cfg.laws if (paper := _paper_error(law, arm)) is not None}
    conditions = [Condition("control period", f"{dt * 1e3:g} ms",
                            {law: law_metrics([r for r in rows if r["law"] == law
                                               and r["control_period"] == dt])
                             for law in cfg.laws})
                  for dt in cfg.periods]
    columns: tuple[str, ...] = DT_COLUMNS
    if any("max_abs_e_z" in r for r in rows):
        i = DT_COLUMNS.index("max_abs_e_y") + 1
        columns = (*DT_COLUMNS[:i], "max_abs_e_z", *DT_COLUMNS[i:])
    files = [write_csv(out / "dt.csv", rows, columns), _figure(rows, cfg, arm, out / "dt.png")]
    return DtStudy(rows, reached, conditions, files, arm)


def _paper_error(law: str, arm: str | None) -> tuple[float, float] | None:
    """The paper's errors of a law, where they can be compared: on the paper's arm only."""
    return None if arm else paper_error(law)


def _figure(rows: list[dict[str, Any]], cfg: DtConfig, arm: str | None, path: Path) -> Path:
    from afsmc.view.plots import plt, save

    axes_of = "xyz" if any("max_abs_e_z" in r for r in rows) else "xy"
    fig, axes = plt.subplots(1, len(axes_of), figsize=(5.5 * len(axes_of), 4.2), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, axis in zip(axes, axes_of, strict=True):
        key = f"max_abs_e_{axis}"
        for i, law in enumerate(cfg.laws):
            pts = [(r["control_period"], r[key]) for r in rows if r["law"] == law
                   and r.get("status") == "ok" and math.isfinite(r.get(key, math.nan))]
            c = colours[i % len(colours)]
            if pts:
                ax.loglog([p[0] * 1e3 for p in pts], [p[1] for p in pts], "o-", color=c,
                          label=law)
            if (paper := _paper_error(law, arm)) is not None:
                ax.axhline(paper["xy".index(axis)], color=c, ls="--", lw=0.9)
        ax.set_xlabel("control period (ms)")
        ax.set_title(f"max |e_{axis}| after convergence" + (f" on {arm}" if arm
                                                             else " (dashed: the paper's)"))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("m")
    axes[0].legend(fontsize=8)
    return save(fig, path)
