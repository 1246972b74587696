"""``afsmc study battery``: each paper law against effects its model does not contain.

Every effect at graded levels (``EFFECTS``, mildest first) on the base scenario of each law
(the paper's, or ``--scenario``: the same path, start and disturbance for every law), beside
the baseline (level 0: the base scenario).
Writes scorecard.csv (law, effect, level, status, errors, chattering, peak torque) and
battery.png: for each law and effect, the most severe level up to which every level still
tracks within ``TRACKS_WITHIN`` (1 mm) after convergence. ``log_dir`` keeps each run's MCAP
log (for ``afsmc validate``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.paper.claims import Condition
from afsmc.study.runner import (
    PAPER_LAWS,
    StudyRunner,
    error_of,
    late_torque_of,
    law_metrics,
    law_raw,
    write_csv,
)

__all__ = ["EFFECTS", "TRACKS_WITHIN", "BatteryConfig", "BatteryStudy", "Effect", "run_battery",
           "tracked_up_to"]

TRACKS_WITHIN = 1e-3  # m: "still tracks" = max |e| after convergence below 1 mm
PHYSICS_STEP = 5e-4  # s: the paper scenario's step, kept when the control period grows


@dataclass(frozen=True)
class Effect:
    """An effect: its scenario keys as a function of the level, the level's unit, the levels."""

    name: str
    unit: str
    levels: tuple[Any, ...]
    overrides: Callable[[Any], dict[str, Any]]
    what: str


def _both(key: str) -> Callable[[Any], dict[str, Any]]:
    return lambda v: {key: [v, v]}


EFFECTS = (
    Effect("joint_damping", "N m s/rad", (1.0, 3.0, 10.0, 30.0, 100.0),
           _both("plant.joint_damping"), "viscous damping on both joints"),
    Effect("joint_friction", "N m", (0.3, 1.0, 3.0, 10.0, 30.0), _both("plant.joint_friction"),
           "MuJoCo friction loss on both joints"),
    Effect("armature", "kg m^2", (0.01, 0.03, 0.1, 0.3, 1.0), _both("plant.armature"),
           "rotor inertia on both joints"),
    Effect("links", "", ("rod",), lambda v: {"plant.links": v},
           "uniform rods instead of point masses (one level: the schema's point | rod)"),
    Effect("torque_limit", "N m", (1000.0, 500.0, 200.0, 100.0, 50.0),
           _both("plant.torque_limit"), "actuator saturation on both joints"),
    Effect("control_delay", "periods", (1, 2, 4, 8, 16), lambda v: {"plant.control_delay": v},
           "torque applied whole control periods late"),
    Effect("control_period", "physics steps", (2, 4, 8, 16),
           lambda v: {"dt": PHYSICS_STEP * v, "plant.substeps": v},
           "control period = level x the 0.5 ms physics step (zero-order hold)"),
    Effect("sensor_noise", "m, rad", (1e-6, 1e-5, 1e-4, 1e-3),
           lambda v: {"noise.tip_position": v, "noise.joint_position": v,
                      "noise.tip_velocity": 100.0 * v, "noise.joint_velocity": 100.0 * v},
           "Gaussian sigma = level on positions (m, rad), 100 x level on velocities (per s)"),
    Effect("quantization", "m, rad", (1e-5, 1e-4, 1e-3, 1e-2),
           lambda v: {"noise.quantization.joint_position": v,
                      "noise.quantization.tip_position": v},
           "encoder resolution = level rad, tip sensor resolution = level m"),
    Effect("payload", "kg", (0.5, 1.0, 2.0, 4.0, 8.0), lambda v: {"plant.payload.mass": v},
           "an unknown point mass at the tip"),
)


@dataclass(frozen=True)
class BatteryConfig:
    duration: float = 4.0  # s per run
    laws: tuple[str, ...] = PAPER_LAWS
    levels: str = "all"  # "all" | "ends": only the mildest and the most severe level
    scenario: str | None = None  # the base condition (None: the paper's; runner.law_raw)


QUICK_BATTERY = BatteryConfig(duration=1.5, levels="ends")


@dataclass
class BatteryStudy:
    rows: list[dict[str, Any]]
    up_to: dict[tuple[str, str], int]  # (law, effect) -> levels tracked (0: not even the first)
    conditions: list[Condition]
    files: list[Path]


def _levels(effect: Effect, which: str) -> tuple[Any, ...]:
    if which == "ends" and len(effect.levels) > 2:
        return (effect.levels[0], effect.levels[-1])
    return effect.levels


def tracked_up_to(rows: list[dict[str, Any]]) -> int:
    """How many of the levels (rows, mildest first) in a row still track within 1 mm."""
    n = 0
    for r in rows:
        if not error_of(r) <= TRACKS_WITHIN:
            break
        n += 1
    return n


def run_battery(runner: StudyRunner, out: Path, cfg: BatteryConfig = BatteryConfig(),
                log_dir: str | None = None) -> BatteryStudy:
    plan: list[tuple[str, int, Any, dict[str, Any]]] = [("none", 0, 0, {})]
    for effect in EFFECTS:
        plan += [(effect.name, i + 1, level, effect.overrides(level))
                 for i, level in enumerate(_levels(effect, cfg.levels))]
    items = [({"law": law, "effect": name, "severity": sev, "level": level},
              law_raw(law, cfg.scenario, duration=cfg.duration, **keys))
             for law in cfg.laws for name, sev, level, keys in plan]
    runner.say(f"study battery: {len(items)} runs ({len(cfg.laws)} laws x {len(plan)} "
               f"settings, {cfg.duration:g} s each)")
    rows = runner.run(items, label="battery", log_dir=log_dir)
    for r in rows:
        r["error"], r["max_abs_tau_late"] = error_of(r), late_torque_of(r)
    up_to = {(law, e.name): tracked_up_to([r for r in rows if r["law"] == law
                                           and r["effect"] == e.name])
             for law in cfg.laws for e in EFFECTS}
    conditions = [Condition("battery", "none (paper scenario)" if name == "none"
                            else f"{name} = {level}",
                            {law: law_metrics([r for r in rows if r["law"] == law
                                               and r["effect"] == name
                                               and r["severity"] == sev])
                             for law in cfg.laws})
                  for name, sev, level, _ in plan]
    columns = ("law", "effect", "severity", "level", "status", "error", "max_abs_e_x",
               "max_abs_e_y", "chattering", "max_abs_tau", "max_abs_tau_late", "message")
    files = [write_csv(out / "scorecard.csv", rows, columns),
             _figure(up_to, rows, cfg, out / "battery.png")]
    return BatteryStudy(rows, up_to, conditions, files)


def level_label(rows: list[dict[str, Any]], effect: str, tracked: int) -> str:
    """The level value a count of tracked levels stands for ("none" for 0)."""
    levels = sorted({(r["severity"], str(r["level"])) for r in rows if r["effect"] == effect})
    return "none" if tracked == 0 else levels[tracked - 1][1]


def _figure(up_to: dict[tuple[str, str], int], rows: list[dict[str, Any]], cfg: BatteryConfig,
            path: Path) -> Path:
    import numpy as np

    from afsmc.view.plots import plt, save

    names = [e.name for e in EFFECTS]
    counts = {e.name: len(_levels(e, cfg.levels)) for e in EFFECTS}
    share = np.array([[up_to[(law, n)] / counts[n] for n in names] for law in cfg.laws])
    fig, ax = plt.subplots(figsize=(12, 3.6))
    ax.imshow(share, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    for i, law in enumerate(cfg.laws):
        for j, n in enumerate(names):
            ax.text(j, i, level_label(rows, n, up_to[(law, n)]), ha="center", va="center",
                    fontsize=8)
    ax.set_xticks(range(len(names)), [f"{e.name}\n({e.unit})" if e.unit else e.name
                                      for e in EFFECTS], fontsize=8)
    ax.set_yticks(range(len(cfg.laws)), cfg.laws)
    ax.set_title("most severe level still tracking within 1 mm after convergence "
                 "(green: all levels)")
    return save(fig, path)
