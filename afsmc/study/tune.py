"""``afsmc study tune``: every paper law tuned by Optuna on the same budget and the same cost.

Each law's free parameters (those its Spec gives a ``tune=`` range, within that range) are searched
by a seeded TPE sampler, the same number of trials per law, in batches of trials run together.
The cost of a set of gains, one for all laws:

    cost = the worst max tracking error after convergence (max of |e_x|, |e_y|, m) over the
           training arms, if every run is ok, its chattering index <= CHATTER_LIMIT and its
           peak torque <= TORQUE_LIMIT;
         = 1 + the summed relative violations of the two limits if a limit is broken (every
           feasible cost is below max_error = 0.5 m, so any feasible set ranks first);
         = 100 + the number of failed runs if a run failed.

Arms are drawn as in scenarios/sweeps/robustness.yaml (nominal parameters within +-20 % of the
true ones, an unknown payload of 0-2 kg), a training set and a separate held-out set. Writes
trials.csv (each finished trial, as it finishes: a Ctrl-C keeps them), tune.csv (held-out cost
of the paper's and the tuned gains per law), tune.png and tuned/<law>.yaml (``afsmc run``).

On an arm from an MJCF (``--arm``): the free parameters are those of the law's arm Spec
(``afsmc.control.registry.resolve_law``: built-in or a user's law), the arms are drawn as in
scenarios/sweeps/arm_robustness.yaml (the nominal model's mass, inertia and length scales, an
unknown payload), and the untuned gains are the base scenario's ("default": there are no paper
gains for another arm).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from pydantic import BaseModel

from afsmc.paper.claims import Condition
from afsmc.scenario.files import apply_overrides, scenario_from_dict, to_yaml
from afsmc.scenario.shipped import scenario_path
from afsmc.study.shared import (
    PAPER_LAWS,
    StudyInterrupted,
    StudyRunner,
    arm_of,
    error_of,
    law_metrics,
    law_raw,
    slug,
    write_csv,
)
from afsmc.sweep.file import load_sweep

__all__ = [
    "CHATTER_LIMIT",
    "TORQUE_LIMIT",
    "Knob",
    "TuneConfig",
    "TuneStudy",
    "cost_of",
    "draw_arms",
    "draws_file",
    "gains_overrides",
    "run_tune",
    "search_space",
]

CHATTER_LIMIT = 50.0  # N m per control step after convergence, the larger joint's C_j
TORQUE_LIMIT = 2000.0  # N m, peak |tau_i| over the whole run (the transient included)
#: the sweep files whose random draws are the tuning's arms: the paper's arm, any other arm
DRAWS = {False: "sweeps/robustness.yaml", True: "sweeps/arm_robustness.yaml"}


@dataclass(frozen=True)
class Knob:
    """One searched scenario key: ``controller.<key>``, searched in [low, high] (log-uniform
    when ``log``), as one value (``scalar``), one per axis (``pair``: <key>_x, <key>_y) or the
    diagonal of a gain matrix (``diag``)."""

    key: str
    low: float
    high: float
    log: bool
    shape: str  # "scalar" | "pair" | "diag"

    @property
    def names(self) -> tuple[str, ...]:
        return (self.key,) if self.shape == "scalar" else (f"{self.key}_x", f"{self.key}_y")


def search_space(law: str, *, arm: bool = False) -> list[Knob]:
    """A law's free parameters and their ranges, as its Spec declares them (``tune=``); ``arm``:
    its arm Spec's (an arm from an MJCF)."""
    from afsmc.control.registry import resolve_law
    from afsmc.control.spec import paper_defaults

    knobs = []
    # a law the user named on the command line: its module is theirs to import
    law_spec = resolve_law(law, imports=True).Spec
    spec = law_spec if arm else paper_defaults(law_spec)
    for name, f in spec.model_fields.items():
        fields = [(f.alias or name, f)]
        if isinstance(f.default, BaseModel):  # a nested section: the rule base
            fields = [(f"{name}.{n}", g) for n, g in type(f.default).model_fields.items()]
        for key, g in fields:
            extra = g.json_schema_extra if isinstance(g.json_schema_extra, dict) else {}
            if "tune" not in extra:
                continue
            low, high = cast("list[float]", extra["tune"])
            d = g.default
            shape = ("diag" if isinstance(d, list) and d and isinstance(d[0], list)
                     else "pair" if isinstance(d, list) else "scalar")
            knobs.append(Knob(key, low, high, bool(extra.get("log")), shape))
    return knobs


@dataclass(frozen=True)
class TuneConfig:
    trials: int = 200  # per law
    batch: int = 10  # trials asked and run together
    train_arms: int = 6
    heldout_arms: int = 20
    duration: float = 3.0  # s per run
    seed: int = 0
    laws: tuple[str, ...] = PAPER_LAWS
    scenario: str | None = None  # the base condition (None: the paper's; shared.law_raw)


QUICK_TUNE = TuneConfig(trials=4, batch=4, train_arms=2, heldout_arms=3, duration=1.5)


@dataclass
class TuneStudy:
    rows: list[dict[str, Any]]  # tune.csv: per law, paper and tuned gains on the held-out arms
    best: dict[str, dict[str, float]]  # law -> tuned parameters
    conditions: list[Condition]
    files: list[Path]
    arm: str | None = None  # an arm from an MJCF (None: the paper's two-link arm)


def gains_overrides(law: str, p: dict[str, float], *, arm: bool = False) -> dict[str, Any]:
    """Dotted scenario overrides for a law's searched parameters (``Knob.names``)."""
    out: dict[str, Any] = {}
    for knob in search_space(law, arm=arm):
        values = [p[n] for n in knob.names]
        out[f"controller.{knob.key}"] = (
            values[0] if knob.shape == "scalar"
            else [[values[0], 0.0], [0.0, values[1]]] if knob.shape == "diag" else values)
    return out


def draws_file(arm: bool = False) -> Path:
    """The shipped sweep file whose random section the tuning's arms are drawn from."""
    return scenario_path(DRAWS[arm])


def draw_arms(n: int, seed: int, *, arm: bool = False) -> list[dict[str, Any]]:
    """n arms as dotted overrides, drawn with the distributions of the robustness sweep
    (``arm``: of the arm sweep, for an arm from an MJCF)."""
    import numpy as np

    spec, _ = load_sweep(draws_file(arm))
    rng = np.random.default_rng(seed)
    variants: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, dist in spec.random.items():
        for variant, v in zip(variants, dist.draw(rng, n), strict=True):
            variant[key] = v
    return variants


def cost_of(rows: list[dict[str, Any]]) -> float:
    """The tuning cost of one set of gains from its runs on the arms (module docstring)."""
    failed = sum(r.get("status") != "ok" for r in rows)
    if failed:
        return 100.0 + failed
    chatter = max(float(r["chattering"]) for r in rows)
    torque = max(float(r["max_abs_tau"]) for r in rows)
    violation = max(0.0, chatter / CHATTER_LIMIT - 1.0) + max(0.0, torque / TORQUE_LIMIT - 1.0)
    return 1.0 + violation if violation > 0 else max(error_of(r) for r in rows)


def _items(law: str, gains: dict[str, Any], arms: list[dict[str, Any]], cfg: TuneConfig,
           tag: dict[str, Any]) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    base = law_raw(law, cfg.scenario, duration=cfg.duration)
    return [({**tag, "arm": i}, apply_overrides(base, list({**gains, **arm}.items())))
            for i, arm in enumerate(arms)]


def _tune_law(runner: StudyRunner, law: str, cfg: TuneConfig, arms: list[dict[str, Any]],
              trials_csv: list[dict[str, Any]], out: Path) -> dict[str, float] | None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # constant_liar is "experimental"
        sampler = optuna.samplers.TPESampler(seed=cfg.seed, constant_liar=True)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    on_arm = arm_of(cfg.scenario) is not None
    space = {n: k for k in search_space(law, arm=on_arm) for n in k.names}
    done = 0
    while done < cfg.trials:
        trials = [study.ask() for _ in range(min(cfg.batch, cfg.trials - done))]
        params = [{n: t.suggest_float(n, k.low, k.high, log=k.log) for n, k in space.items()}
                  for t in trials]
        items = [it for j, p in enumerate(params)
                 for it in _items(law, gains_overrides(law, p, arm=on_arm), arms, cfg,
                                  {"trial": j})]
        try:
            rows = runner.run(items, label=f"tune_{law}")
        except StudyInterrupted:
            for t in trials:
                study.tell(t, state=optuna.trial.TrialState.FAIL)
            raise
        for j, (t, p) in enumerate(zip(trials, params, strict=True)):
            cost = cost_of([r for r in rows if r["trial"] == j])
            study.tell(t, cost)
            trials_csv.append({"law": law, "trial": t.number, "cost": cost, **p})
        done += len(trials)
        write_csv(out / "trials.csv", trials_csv, _trial_columns(cfg.laws, on_arm))
        runner.say(f"study tune {law}: {done}/{cfg.trials} trials, best cost "
                   f"{study.best_value:.3g}")
    return dict(study.best_params) if done else None


def _trial_columns(laws: tuple[str, ...], arm: bool) -> list[str]:
    names: list[str] = []
    for law in laws:
        names += [n for k in search_space(law, arm=arm) for n in k.names if n not in names]
    return ["law", "trial", "cost", *names]


def base_gains(arm: str | None) -> str:
    """What the untuned gains are called: the paper's on its arm, the defaults on another."""
    return "paper" if arm is None else "default"


def run_tune(runner: StudyRunner, out: Path, cfg: TuneConfig = TuneConfig()) -> TuneStudy:
    arm = arm_of(cfg.scenario)
    on_arm = arm is not None
    train = draw_arms(cfg.train_arms, cfg.seed, arm=on_arm)
    heldout = draw_arms(cfg.heldout_arms, cfg.seed + 1, arm=on_arm)
    runner.say(f"study tune: {len(cfg.laws)} laws x {cfg.trials} trials x {len(train)} arms, "
               f"then {len(heldout)} held-out arms")
    trials_csv: list[dict[str, Any]] = []
    best: dict[str, dict[str, float]] = {}
    try:
        for law in cfg.laws:
            found = _tune_law(runner, law, cfg, train, trials_csv, out)
            if found is not None:
                best[law] = found
    finally:  # a Ctrl-C keeps what was found: the tuned scenario files of the finished laws
        for law, p in best.items():
            _write_tuned(out / "tuned" / f"{slug(law)}.yaml", law, p, cfg.scenario, on_arm)
    items = [it for law in cfg.laws for gains, which in (
        ({}, base_gains(arm)), (gains_overrides(law, best[law], arm=on_arm), "tuned"))
             for it in _items(law, gains, heldout, cfg, {"law": law, "gains": which})]
    rows = runner.run(items, label="tune_heldout")
    table, conditions = _summarize(rows, cfg, base_gains(arm))
    files = [write_csv(out / "tune.csv", table, ("law", "gains", "cost", "worst_error",
                                                 "chattering", "max_abs_tau", "failed")),
             out / "trials.csv", *(out / "tuned" / f"{slug(law)}.yaml" for law in best),
             _figure(table, base_gains(arm), out / "tune.png")]
    return TuneStudy(table, best, conditions, files, arm)


def _summarize(rows: list[dict[str, Any]], cfg: TuneConfig, untuned: str
               ) -> tuple[list[dict[str, Any]], list[Condition]]:
    table = []
    conditions = []
    for which in (untuned, "tuned"):
        laws = {}
        for law in cfg.laws:
            rs = [r for r in rows if r["law"] == law and r["gains"] == which]
            ok = [r for r in rs if r.get("status") == "ok"]
            table.append({"law": law, "gains": which, "cost": cost_of(rs),
                          "worst_error": max((error_of(r) for r in ok), default=math.nan),
                          "chattering": max((float(r["chattering"]) for r in ok),
                                            default=math.nan),
                          "max_abs_tau": max((float(r["max_abs_tau"]) for r in ok),
                                             default=math.nan),
                          "failed": len(rs) - len(ok)})
            laws[law] = law_metrics(rs)
        conditions.append(Condition(f"{which} gains", f"held-out arms (worst of "
                                    f"{cfg.heldout_arms})", laws))
    return table, conditions


def _write_tuned(path: Path, law: str, p: dict[str, float], scenario: str | None,
                 arm: bool) -> Path:
    raw = apply_overrides(law_raw(law, scenario),
                          list(gains_overrides(law, p, arm=arm).items()))
    raw["name"] = f"tuned_{slug(law)}"
    raw["description"] = f"{law} with the gains found by afsmc study tune"
    scn = scenario_from_dict(raw, source=str(path), imports=True)  # the user's --laws
    path.parent.mkdir(parents=True, exist_ok=True)
    header = (f"# {law}: the base scenario with the gains tuned by `afsmc study tune` (cost: "
              "worst error over the training arms;\n# see afsmc/study/tune.py). Run: "
              f"afsmc run {path.name}\n")
    path.write_text(header + to_yaml(scn), encoding="utf-8")
    return path


def _figure(table: list[dict[str, Any]], untuned: str, path: Path) -> Path:
    import numpy as np

    from afsmc.view.plots import plt, save

    laws = list(dict.fromkeys(r["law"] for r in table))
    fig, ax = plt.subplots(figsize=(7.5, 4))
    x = np.arange(len(laws))
    for off, which in ((-0.2, untuned), (0.2, "tuned")):
        vals = [next(r["cost"] for r in table if r["law"] == law and r["gains"] == which)
                for law in laws]
        ax.bar(x + off, vals, 0.4, label=f"{which} gains")
    ax.set_yscale("log")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.set_xticks(x, laws)
    ax.set_ylabel("held-out cost (m; >= 1: a limit broken)")
    ax.set_title("worst max error after convergence over the held-out arms")
    ax.legend()
    ax.grid(True, axis="y", which="both", alpha=0.3)
    return save(fig, path)
