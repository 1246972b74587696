"""``afsmc study match``: can any reading of what the paper leaves open reproduce its table?

The open choices (``afsmc.paper.choices``, each with its range and reason) are searched by a
seeded TPE sampler on a fixed budget of trials, every value the paper states staying fixed.
A trial is one reading: the shared choices (path, start, disturbance, feedback, control period)
set once for all five steps, each adaptive law's own choices for its step; it runs the five
paper laws and scores our table against the paper's by

    distance = mean over cells of |log10(ours / paper)|   (a cell: max |e_x| or |e_y| of a step)

Guard against fitting noise: the search minimises the distance over ``FIT_CELLS`` only; the
``held-out`` cells (one per step, the other axis) say how well the fitted reading predicts
what it was not fitted to. Trial 0 is our reading (the shipped scenarios), so the search starts
from today's gap. A failed run's cells count as ``FAILED_ERROR`` (max_error, 0.5 m).

Writes trials.csv (each finished trial: distances, our cells, the values; a Ctrl-C keeps them)
and closest/<law>.yaml (the closest reading's scenarios, for ``afsmc run``). Importance of each
choice: optuna's PED-ANOVA (how differently the best 10 % of trials use a choice's range).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from afsmc.paper.choices import CHOICES, overrides, param_name, readings
from afsmc.paper.claims import Condition
from afsmc.paper.results import PAPER_RESULTS
from afsmc.scenario.files import scenario_from_dict, to_yaml
from afsmc.study.shared import (
    PAPER_LAWS,
    PAPER_STEP,
    StudyInterrupted,
    StudyRunner,
    law_metrics,
    law_raw,
    write_csv,
)

__all__ = ["CELLS", "FACTOR", "FIT_CELLS", "MatchConfig", "MatchStudy", "cell_name",
           "distance", "run_match", "worst_ratio"]

#: (step, axis) of every cell of the paper's table
CELLS = tuple((p.step, axis) for p in PAPER_RESULTS for axis in "xy")
PAPER_CELL = {(p.step, axis): (p.max_e_x if axis == "x" else p.max_e_y)
              for p in PAPER_RESULTS for axis in "xy"}
#: the cells the search fits: one per step, alternating axes, so that each law's own choices are
#: fitted on one of its cells and judged on the other, and the shared ones on both axes
FIT_CELLS = (("1", "x"), ("2", "y"), ("3-1", "x"), ("3-2", "y"), ("3-3", "x"))
HELD_OUT = tuple(c for c in CELLS if c not in FIT_CELLS)
FAILED_ERROR = 0.5  # m: a failed run's error (the scenario's max_error)
FACTOR = 2.0  # "reproduces the table": every cell within this factor of the paper's


@dataclass(frozen=True)
class MatchConfig:
    trials: int = 300  # readings tried, trial 0 ours (sized to 15 min on 2 workers: README)
    batch: int = 8  # trials asked and run together
    duration: float = 10.0  # s, the paper scenarios' (the duration choice: not searched)
    seed: int = 0


QUICK_MATCH = MatchConfig(trials=4, batch=2, duration=1.5)


@dataclass
class MatchStudy:
    trials: list[dict[str, Any]]  # trials.csv rows
    ours: dict[int, dict[tuple[str, str], float]]  # trial -> our cells (m)
    reading: int  # the trial of our reading (0)
    best: int  # the trial closest on the fitted cells
    values: dict[int, dict[str, Any]]  # trial -> the choices' values
    importances: dict[str, float] | None  # None: too few trials to say
    within: int  # trials with every cell within FACTOR
    conditions: list[Condition]  # the claims under our reading and under the closest
    files: list[Path]
    cfg: MatchConfig


def cell_name(cell: tuple[str, str]) -> str:
    return f"e_{cell[1]}_{cell[0]}"


def distance(ours: dict[tuple[str, str], float], cells: tuple[tuple[str, str], ...]) -> float:
    """Mean |log10(ours / paper)| over ``cells``."""
    return sum(abs(math.log10(ours[c] / PAPER_CELL[c])) for c in cells) / len(cells)


def worst_ratio(ours: dict[tuple[str, str], float]) -> float:
    """The largest factor between ours and the paper's over every cell (>= 1)."""
    return max(10 ** abs(math.log10(ours[c] / PAPER_CELL[c])) for c in CELLS)


def _cells(rows: list[dict[str, Any]]) -> dict[tuple[str, str], float]:
    out = {}
    for r in rows:
        step = PAPER_STEP[r["law"]]
        for axis in "xy":
            v = r.get(f"max_abs_e_{axis}")
            ok = r.get("status") == "ok" and isinstance(v, float) and v > 0
            out[(step, axis)] = float(v) if ok else FAILED_ERROR  # type: ignore[arg-type]
    return out


def _suggest(trial: Any) -> dict[str, Any]:
    values: dict[str, Any] = {}
    for c in CHOICES:
        if not c.searched:
            continue
        for law in c.laws or (None,):
            name = param_name(c, law)
            values[name] = (trial.suggest_categorical(name, list(c.options)) if c.options
                            else trial.suggest_float(name, c.low, c.high, log=c.log))
    return values


def _items(values: dict[str, Any], cfg: MatchConfig, j: int
           ) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    return [({"trial": j, "law": law},
             law_raw(law, None, duration=cfg.duration, **overrides(law, values)))
            for law in PAPER_LAWS]


def run_match(runner: StudyRunner, out: Path, cfg: MatchConfig = MatchConfig()) -> MatchStudy:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # constant_liar is "experimental"
        sampler = optuna.samplers.TPESampler(seed=cfg.seed, constant_liar=True)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    study.enqueue_trial(readings())
    n_choices = len(readings())
    runner.say(f"study match: {cfg.trials} readings of {n_choices} open choices x 5 paper "
               f"laws, {cfg.duration:g} s runs, fitted on {len(FIT_CELLS)} of "
               f"{len(CELLS)} cells")
    trials: list[dict[str, Any]] = []
    ours: dict[int, dict[tuple[str, str], float]] = {}
    values: dict[int, dict[str, Any]] = {}
    rows_of: dict[int, list[dict[str, Any]]] = {}
    columns = ["trial", "fit", "held_out", "all", "worst_ratio",
               *(cell_name(c) for c in CELLS), *readings()]
    while len(trials) < cfg.trials:
        asked = [study.ask() for _ in range(min(cfg.batch, cfg.trials - len(trials)))]
        vals = [_suggest(t) for t in asked]
        items = [it for t, v in zip(asked, vals, strict=True) for it in _items(v, cfg, t.number)]
        try:
            rows = runner.run(items, label="match", batch=len(PAPER_LAWS))
        except StudyInterrupted:
            for t in asked:
                study.tell(t, state=optuna.trial.TrialState.FAIL)
            raise
        for t, v in zip(asked, vals, strict=True):
            mine = [r for r in rows if r["trial"] == t.number]
            cells = _cells(mine)
            fit = distance(cells, FIT_CELLS)
            study.tell(t, fit)
            ours[t.number], values[t.number], rows_of[t.number] = cells, v, mine
            trials.append({"trial": t.number, "fit": fit, "held_out": distance(cells, HELD_OUT),
                           "all": distance(cells, CELLS), "worst_ratio": worst_ratio(cells),
                           **{cell_name(c): cells[c] for c in CELLS}, **v})
        write_csv(out / "trials.csv", trials, columns)
        runner.say(f"study match: {len(trials)}/{cfg.trials} readings, closest on the fitted "
                   f"cells {study.best_value:.3g}")
    best = study.best_trial.number
    conditions = [Condition("match", name, {r["law"]: law_metrics([r]) for r in rows_of[n]})
                  for name, n in (("our reading", 0), ("closest reading", best))]
    files = [out / "trials.csv",
             *_write_closest(out / "closest", values[best], cfg)]
    return MatchStudy(trials, {0: ours[0], best: ours[best]}, 0, best, values,
                      _importances(study), sum(t["worst_ratio"] <= FACTOR for t in trials),
                      conditions, files, cfg)


MIN_TRIALS_FOR_IMPORTANCE = 20  # PED-ANOVA compares the best tenth with the rest: 2 or more


def _importances(study: Any) -> dict[str, float] | None:
    import optuna

    if len(study.trials) < MIN_TRIALS_FOR_IMPORTANCE:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return dict(optuna.importance.get_param_importances(
                study, evaluator=optuna.importance.PedAnovaImportanceEvaluator()))
    except (ValueError, RuntimeError, ZeroDivisionError):  # too few trials
        return None


def _write_closest(folder: Path, values: dict[str, Any], cfg: MatchConfig) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for law in PAPER_LAWS:
        raw = law_raw(law, None, duration=cfg.duration, **overrides(law, values))
        raw["name"] = f"closest_{law}"
        raw["description"] = (f"step {PAPER_STEP[law]} under the closest reading found by "
                              "afsmc study match")
        path = folder / f"{law}.yaml"
        path.write_text("# the closest reading of the paper's open choices found by `afsmc "
                        "study match` (afsmc/study/match.py)\n"
                        + to_yaml(scenario_from_dict(raw, source=str(path))), encoding="utf-8")
        paths.append(path)
    return paths
