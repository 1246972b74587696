"""``afsmc study dt|tune|battery|all|match``: run the studies into one folder, write the report.

Sizes: the full studies (``DtConfig``, ``TuneConfig``, ``BatteryConfig``, ``MatchConfig``
defaults) are sized for the batch engine; ``quick=True`` gives a small version (a smoke test of
the whole pipeline). ``laws`` (any ``controller.type``: built-in, entry point, import path) and
``scenario`` (the base condition instead of the paper's) choose what dt, tune and battery
study; ``arm`` (a shipped arm from an MJCF, or an arm scenario file) makes the base condition
that arm's scenario (``ARM_SCENARIOS``), and the claims are judged on its runs. match always
reproduces the paper's table with its five laws. Layout of ``out``: dt/, tune/
(tuned/<law>.yaml), battery/, match/, report.md (every invocation writes the report of the
studies it ran).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from afsmc.errors import UserError
from afsmc.study.battery import EFFECTS, QUICK_BATTERY, BatteryConfig, effects_on, run_battery
from afsmc.study.dt import QUICK_DT, DtConfig, run_dt
from afsmc.study.match import CELLS, FIT_CELLS, QUICK_MATCH, MatchConfig, run_match
from afsmc.study.report import StudyResults, write_report
from afsmc.study.shared import PAPER_LAWS, StudyInterrupted, StudyRunner, arm_of, law_raw
from afsmc.study.tune import QUICK_TUNE, TuneConfig, run_tune

__all__ = ["STUDIES", "arm_base", "check_inputs", "describe_sizes", "run_studies"]

STUDIES = ("dt", "tune", "battery")  # "all"; "match" is asked for by name


def arm_base(arm: str) -> str:
    """The base scenario file of ``--arm``: a shipped arm's scenario (``ARM_SCENARIOS``), or a
    scenario file (or a shipped scenario's name) of an arm from an MJCF; a ``UserError`` naming
    ``--arm`` otherwise."""
    from afsmc.arm.chain import SHIPPED_ARMS
    from afsmc.scenario.files import read_yaml, refuse_other_kind
    from afsmc.scenario.shipped import ARM_SCENARIOS, resolve, scenario_path

    if arm in ARM_SCENARIOS:
        return str(scenario_path(ARM_SCENARIOS[arm]))
    if arm in SHIPPED_ARMS:  # the paper's two-link arm
        raise UserError(f"--arm {arm}: the paper's arm is the studies' default: leave --arm out")
    try:
        path = resolve(arm)
    except UserError:
        raise UserError(f"--arm {arm}: not a shipped arm ({', '.join(ARM_SCENARIOS)}) nor a "
                        "scenario file") from None
    try:
        raw = read_yaml(path)
    except UserError as exc:
        raise UserError(f"--arm {exc}") from None
    refuse_other_kind(raw, source=f"--arm {arm}", expected="scenario")
    if arm_of(str(path)) is None:
        raise UserError(f"--arm {arm}: not a scenario of an arm from an MJCF (no plant.arm): "
                        "give the paper arm's scenarios as --scenario")
    return str(path)


def check_inputs(laws: tuple[str, ...], scenario: str | None,
                 label: str | None = None) -> tuple[str, ...]:
    """The laws as ``controller.type`` resolves them, every law's base scenario validated and
    preflighted; a ``UserError`` naming ``--laws`` or ``label`` (default ``--scenario FILE``;
    ``--arm NAME`` when ``scenario`` is its file) otherwise (nothing run). On an arm from an
    MJCF a law runs with its Spec's defaults (no paper gains there)."""
    from afsmc.control.registry import ALIASES, UnknownLaw, resolve_law
    from afsmc.scenario.build import build
    from afsmc.scenario.files import read_yaml, refuse_other_kind, scenario_from_dict

    if not laws:
        raise UserError("--laws: name at least one law")
    if scenario is not None:
        try:
            raw = read_yaml(scenario)  # a missing or malformed file: one line naming it
        except UserError as exc:
            raise UserError(f"--scenario {exc}") from None
        label = label or f"--scenario {scenario}"
        refuse_other_kind(raw, source=label, expected="scenario")
        if not isinstance(raw, dict):
            raise UserError(f"{label}: the scenario is not a mapping")
    arm = arm_of(scenario)
    names = tuple(dict.fromkeys(ALIASES.get(law, law) for law in laws))
    for law in names:
        try:  # on an arm from an MJCF its schema says which laws run there
            if arm is None:
                resolve_law(law, imports=True)  # named on the command line: chosen
        except UnknownLaw as exc:
            raise UserError(f"--laws {law}: {exc}") from None
        source = (label if scenario and label else "--laws") + f" ({law})"
        try:
            build(scenario_from_dict(law_raw(law, scenario), source=source, imports=True))
        except UserError as exc:
            raise UserError(str(exc) if str(exc).startswith(source) else f"{source}: {exc}"
                            ) from None
    return names


def _file_law(scenario: str | None) -> str:
    from afsmc.scenario.files import read_yaml

    raw = read_yaml(scenario) if scenario else None
    ctrl = raw.get("controller") if isinstance(raw, dict) else None
    return str(ctrl.get("type")) if isinstance(ctrl, dict) else "none"


def _shown(scenario: str, arm: str | None) -> str:
    """A base scenario file as the report names it (``--arm``'s shipped one from
    scenarios/)."""
    from afsmc.scenario.shipped import scenarios_dir

    if arm is None:
        return scenario
    try:
        return (Path("scenarios") / Path(scenario).resolve().relative_to(
            scenarios_dir().resolve())).as_posix()
    except ValueError:
        return scenario


def _period(s: float) -> str:
    return f"{s * 1e3:g} ms" if s >= 1e-4 else f"{s * 1e6:g} us"


def describe_sizes(cfg: dict[str, object], chosen: tuple[str, ...],
                   arm: str | None = None) -> list[str]:
    """The sizes of the chosen studies, in words (``arm``: on an arm from an MJCF)."""
    out = []
    if "dt" in chosen:
        d: DtConfig = cfg["dt"]  # type: ignore[assignment]
        out.append(f"dt: {len(d.periods)} control periods from {_period(max(d.periods))} to "
                   f"{_period(min(d.periods))}, one {d.duration:g} s run per law and period")
    if "tune" in chosen:
        t: TuneConfig = cfg["tune"]  # type: ignore[assignment]
        out.append(f"tune: {t.trials} Optuna trials per law ({t.batch} at a time, seed "
                   f"{t.seed}), each scored on {t.train_arms} training arms; paper and tuned "
                   f"gains then scored on {t.heldout_arms} held-out arms; {t.duration:g} s runs")
    if "battery" in chosen:
        b: BatteryConfig = cfg["battery"]  # type: ignore[assignment]
        effects = effects_on(arm)
        counts = [min(2, len(e.levels)) if b.levels == "ends" else len(e.levels)
                  for e in effects]
        of_all = ("" if len(effects) == len(EFFECTS) else f" of the {len(EFFECTS)} (the others "
                  "have no meaning on an arm from an MJCF)")
        out.append(f"battery: {len(effects)} effects{of_all} at {min(counts)} to {max(counts)} "
                   "levels "
                   f"each ({'the mildest and the most severe' if b.levels == 'ends' else 'every'}"
                   f" level; {sum(counts)} settings and the baseline), one {b.duration:g} s "
                   "run per law and setting")
    if "match" in chosen:
        m: MatchConfig = cfg["match"]  # type: ignore[assignment]
        out.append(f"match: {m.trials} readings of the open choices ({m.batch} at a time, "
                   f"seed {m.seed}; the first is ours), each the five paper laws in one "
                   f"{m.duration:g} s run, fitted on {len(FIT_CELLS)} of the table's "
                   f"{len(CELLS)} cells")
    return out


def run_studies(which: str, out: Path, *, quick: bool = False, workers: int = 0,
                scheduler: str | None = None, trials: int | None = None,
                logs: bool = False, quiet: bool = False, laws: tuple[str, ...] | None = None,
                scenario: str | None = None, arm: str | None = None,
                configs: dict[str, object] | None = None) -> tuple[StudyResults, Path]:
    """Run ``which`` ("dt", "tune", "battery", "all" or "match") and write ``out``/report.md.

    ``laws`` and ``scenario`` (a file) choose the laws and the base condition of dt, tune and
    battery (default: the paper's five laws on the paper's scenarios); ``arm`` (``--arm``: a
    shipped arm from an MJCF or an arm scenario file, ``arm_base``) instead of ``scenario``
    runs them on that arm and judges the claims there; ``configs`` replaces a
    study's configuration (tests use tiny ones); ``trials`` sets the tuning trials per law, or
    the readings match tries; ``logs`` keeps the battery's MCAP logs in battery/logs. Raises
    ``UserError`` for bad laws or scenario before anything runs, ``StudyInterrupted`` on Ctrl-C
    after writing what finished.
    """
    chosen = STUDIES if which == "all" else (which,)
    if which == "match" and (laws is not None or scenario is not None or arm is not None):
        flag = ("--laws" if laws is not None else "--scenario" if scenario is not None
                else "--arm")
        raise UserError(f"{flag}: study match reproduces the paper's table: its five laws on "
                        "its scenarios")
    if arm is not None:
        if scenario is not None:
            raise UserError("--arm: give --arm or --scenario, not both (--arm takes an arm "
                            "scenario file too)")
        scenario = arm_base(arm)
    names = check_inputs(laws if laws is not None else PAPER_LAWS, scenario,
                         None if arm is None else f"--arm {arm}")
    cfg: dict[str, object] = {"dt": QUICK_DT if quick else DtConfig(),
                              "tune": QUICK_TUNE if quick else TuneConfig(),
                              "battery": QUICK_BATTERY if quick else BatteryConfig(),
                              "match": QUICK_MATCH if quick else MatchConfig()}
    cfg.update(configs or {})
    if laws is not None or scenario is not None:  # else each config's own (the paper's) laws
        for k in STUDIES:
            cfg[k] = replace(cfg[k], laws=names, scenario=scenario)  # type: ignore[type-var]
    if trials is not None:
        for k in ("tune", "match"):
            cfg[k] = replace(cfg[k], trials=trials)  # type: ignore[type-var]
    command = (f"afsmc study {which}" + (" --quick" if quick else "")
               + (f" --laws {','.join(laws)}" if laws is not None else "")
               + (f" --scenario {scenario}" if scenario and arm is None else "")
               + (f" --arm {arm}" if arm is not None else ""))
    res = StudyResults(command=command, arm=arm_of(scenario))
    studied = dict.fromkeys(law for k in chosen for law in getattr(cfg[k], "laws", PAPER_LAWS))
    res.notes.append("laws: " + ", ".join(studied)
                     + "; base condition: " + (f"{_shown(scenario, arm)} (every law's "
                                               "controller as afsmc/study/shared.py law_raw "
                                               "says)" if scenario else "the paper's scenarios")
                     + ("; arm: the scenario's (the shipped two-link arm)" if res.arm is None
                        else f"; arm: {res.arm}, an arm from an MJCF: every run drives it "
                        "and the paper's claims are judged on its runs (the file's law, "
                        f"{_file_law(scenario)}, keeps the file's gains, every other law gets "
                        "its arm Spec's defaults; an event after a run's end is left out)"))
    res.notes += [f"sizes ({'quick' if quick else 'full'}): {s}"
                  for s in describe_sizes(cfg, chosen, res.arm)]
    t0 = time.perf_counter()
    try:
        with StudyRunner(workers=workers, scheduler=scheduler, quiet=quiet,
                         journal=out / "runs.jsonl") as runner:
            res.notes.append("engine: " + (scheduler or (f"a LocalCluster of {workers} "
                                                         "workers" if workers else "serial")))
            if "dt" in chosen:
                res.dt = run_dt(runner, out / "dt", cfg["dt"])  # type: ignore[arg-type]
            if "tune" in chosen:
                res.tune = run_tune(runner, out / "tune", cfg["tune"])  # type: ignore[arg-type]
            if "battery" in chosen:
                res.battery = run_battery(runner, out / "battery",
                                          cfg["battery"],  # type: ignore[arg-type]
                                          log_dir=str(out / "battery" / "logs") if logs
                                          else None)
            if "match" in chosen:
                res.match = run_match(runner, out / "match",
                                      cfg["match"])  # type: ignore[arg-type]
    except StudyInterrupted:
        res.seconds = time.perf_counter() - t0
        res.notes.append("interrupted: the studies that had finished are reported")
        write_report(res, out)
        raise
    res.seconds = time.perf_counter() - t0
    return res, write_report(res, out)
