"""``afsmc study battery``: each paper law against effects its model does not contain.

Every effect at graded levels (``EFFECTS``, mildest first) on the base scenario of each law
(the paper's, or ``--scenario``: the same path, start and disturbance for every law), beside
the baseline (level 0: the base scenario).
Writes scorecard.csv (law, effect, level, status, errors, chattering, peak torque) and
battery.png: for each law and effect, the most severe level up to which every level still
tracks within ``TRACKS_WITHIN`` (1 mm) after convergence. ``log_dir`` keeps each run's MCAP
log (for ``afsmc validate``). On an arm from an MJCF (``--arm``) an effect runs with its keys in
the arm schema (``Effect.on_arm``); one that has no meaning there is skipped, and says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.paper.claims import Condition
from afsmc.study.shared import (
    PAPER_LAWS,
    StudyRunner,
    arm_of,
    error_of,
    late_torque_of,
    law_metrics,
    law_raw,
    write_csv,
)

__all__ = ["EFFECTS", "TRACKS_WITHIN", "BatteryConfig", "BatteryStudy", "Effect", "effects_on",
           "run_battery", "tracked_up_to"]

TRACKS_WITHIN = 1e-3  # m: "still tracks" = max |e| after convergence below 1 mm
PHYSICS_STEP = 5e-4  # s: the paper scenario's step, kept when the control period grows


@dataclass(frozen=True)
class Effect:
    """An effect: its scenario keys as a function of the level, the level's unit, the levels;
    ``on_arm``: its keys on an arm from an MJCF (the arm schema, ``what_on_arm``), or None with
    ``not_on_arm``, why it has no meaning there."""

    name: str
    unit: str
    levels: tuple[Any, ...]
    overrides: Callable[[Any], dict[str, Any]]
    what: str
    on_arm: Callable[[Any], dict[str, Any]] | None = None
    not_on_arm: str = ""
    what_on_arm: str = ""  # where ``what`` does not say it on an arm


def _both(key: str) -> Callable[[Any], dict[str, Any]]:
    return lambda v: {key: [v, v]}


def _sensor_noise(v: Any) -> dict[str, Any]:
    return {"noise.tip_position": v, "noise.joint_position": v,
            "noise.tip_velocity": 100.0 * v, "noise.joint_velocity": 100.0 * v}


def _payload(v: Any) -> dict[str, Any]:
    return {"plant.payload.mass": v}


EFFECTS = (
    Effect("joint_damping", "N m s/rad", (1.0, 3.0, 10.0, 30.0, 100.0),
           _both("plant.joint_damping"), "viscous damping on both joints",
           on_arm=lambda v: {"plant.joint_damping": v},
           what_on_arm="viscous damping on every joint, added to the file's"),
    Effect("joint_friction", "N m", (0.3, 1.0, 3.0, 10.0, 30.0), _both("plant.joint_friction"),
           "MuJoCo friction loss on both joints", on_arm=lambda v: {"plant.joint_friction": v},
           what_on_arm="MuJoCo friction loss on every joint, added to the file's"),
    Effect("armature", "kg m^2", (0.01, 0.03, 0.1, 0.3, 1.0), _both("plant.armature"),
           "rotor inertia on both joints", on_arm=lambda v: {"plant.armature": v},
           what_on_arm="rotor inertia on every joint, added to the file's"),
    Effect("links", "", ("rod",), lambda v: {"plant.links": v},
           "uniform rods instead of point masses (one level: the schema's point | rod)",
           not_on_arm="the paper arm's two point masses: an MJCF has its own bodies"),
    Effect("torque_limit", "N m", (1000.0, 500.0, 200.0, 100.0, 50.0),
           _both("plant.torque_limit"), "actuator saturation on both joints",
           on_arm=lambda v: {"plant.torque_limit": v},
           what_on_arm="actuator saturation on every joint"),
    Effect("control_delay", "periods", (1, 2, 4, 8, 16), lambda v: {"plant.control_delay": v},
           "torque applied whole control periods late",
           on_arm=lambda v: {"plant.control_delay": v}),
    Effect("control_period", "physics steps", (2, 4, 8, 16),
           lambda v: {"dt": PHYSICS_STEP * v, "plant.substeps": v},
           "control period = level x the 0.5 ms physics step (zero-order hold)",
           on_arm=lambda v: {"dt": PHYSICS_STEP * v, "plant.substeps": v}),
    Effect("sensor_noise", "m, rad", (1e-6, 1e-5, 1e-4, 1e-3), _sensor_noise,
           "Gaussian sigma = level on positions (m, rad), 100 x level on velocities (per s)",
           on_arm=_sensor_noise),
    Effect("quantization", "m, rad", (1e-5, 1e-4, 1e-3, 1e-2),
           lambda v: {"noise.quantization.joint_position": v,
                      "noise.quantization.tip_position": v},
           "encoder resolution = level rad, tip sensor resolution = level m",
           on_arm=lambda v: {"noise.quantization.joint_position": v,
                             "noise.quantization.tip_position": v}),
    Effect("payload", "kg", (0.5, 1.0, 2.0, 4.0, 8.0), _payload,
           "an unknown point mass at the tip", on_arm=_payload,
           what_on_arm="an unknown point mass at the tool (the scenario's payload offset)"),
)


def effects_on(arm: str | None) -> tuple[Effect, ...]:
    """The effects the battery runs: all on the paper's arm, those with ``on_arm`` on another."""
    return EFFECTS if arm is None else tuple(e for e in EFFECTS if e.on_arm is not None)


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
    arm: str | None = None  # an arm from an MJCF (None: the paper's two-link arm)

    @property
    def effects(self) -> tuple[Effect, ...]:
        """The effects run (on an arm: those with a meaning there)."""
        return effects_on(self.arm)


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
    arm = arm_of(cfg.scenario)
    effects = effects_on(arm)
    plan: list[tuple[str, int, Any, dict[str, Any]]] = [("none", 0, 0, {})]
    for effect in effects:
        keys = effect.overrides if arm is None else effect.on_arm
        assert keys is not None  # effects_on: an arm's effects have on_arm
        plan += [(effect.name, i + 1, level, keys(level))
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
             for law in cfg.laws for e in effects}
    baseline = "none (paper scenario)" if arm is None else f"none ({arm}'s scenario)"
    conditions = [Condition("battery", baseline if name == "none" else f"{name} = {level}",
                            {law: law_metrics([r for r in rows if r["law"] == law
                                               and r["effect"] == name
                                               and r["severity"] == sev])
                             for law in cfg.laws})
                  for name, sev, level, _ in plan]
    spatial = ("max_abs_e_z",) if any("max_abs_e_z" in r for r in rows) else ()
    columns = ("law", "effect", "severity", "level", "status", "error", "max_abs_e_x",
               "max_abs_e_y", *spatial, "chattering", "max_abs_tau", "max_abs_tau_late",
               "message")
    files = [write_csv(out / "scorecard.csv", rows, columns),
             _figure(up_to, rows, cfg, effects, arm, out / "battery.png")]
    return BatteryStudy(rows, up_to, conditions, files, arm)


def level_label(rows: list[dict[str, Any]], effect: str, tracked: int) -> str:
    """The level value a count of tracked levels stands for ("none" for 0)."""
    levels = sorted({(r["severity"], str(r["level"])) for r in rows if r["effect"] == effect})
    return "none" if tracked == 0 else levels[tracked - 1][1]


def _figure(up_to: dict[tuple[str, str], int], rows: list[dict[str, Any]], cfg: BatteryConfig,
            effects: tuple[Effect, ...], arm: str | None, path: Path) -> Path:
    import numpy as np

    from afsmc.view.plots import plt, save

    names = [e.name for e in effects]
    counts = {e.name: len(_levels(e, cfg.levels)) for e in effects}
    share = np.array([[up_to[(law, n)] / counts[n] for n in names] for law in cfg.laws])
    fig, ax = plt.subplots(figsize=(12, 3.6))
    ax.imshow(share, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    for i, law in enumerate(cfg.laws):
        for j, n in enumerate(names):
            ax.text(j, i, level_label(rows, n, up_to[(law, n)]), ha="center", va="center",
                    fontsize=8)
    ax.set_xticks(range(len(names)), [f"{e.name}\n({e.unit})" if e.unit else e.name
                                      for e in effects], fontsize=8)
    ax.set_yticks(range(len(cfg.laws)), cfg.laws)
    ax.set_title("most severe level still tracking within 1 mm after convergence "
                 "(green: all levels)" + (f" on {arm}" if arm else ""))
    return save(fig, path)
