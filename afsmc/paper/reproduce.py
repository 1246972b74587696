"""``afsmc reproduce``: the paper's section 7 rerun, validated, measured and written up.

Runs the five paper scenarios, the baselines and the payload experiments; logs each run to
``DIR/logs``; validates every log against the analytic model; times every control law; draws the
counterparts of the paper's Figs. 3-16; and writes ``DIR/report.md`` (afsmc.paper.report).
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from pathlib import Path

from afsmc.bench.cost import controller_call_us
from afsmc.check.validate import validate_log
from afsmc.log.logged_run import run_and_log
from afsmc.paper.figures import draw_figures
from afsmc.paper.report import write_report
from afsmc.paper.reproduction import Reproduction
from afsmc.paper.results import STEP_SCENARIOS
from afsmc.scenario.build import make_controller
from afsmc.scenario.files import apply_overrides, read_yaml, scenario_from_dict
from afsmc.scenario.schema import Scenario
from afsmc.scenario.shipped import BASELINES, scenario_path
from afsmc.sim.result import RunResult

__all__ = ["GROUP_RUNS", "RUNS", "Reproduction", "reproduce", "run_scenario", "time_laws"]

#: the runs of the reproduction by role: name -> shipped scenario
GROUP_RUNS = {
    "paper": {f"step{step}": rel for step, rel in STEP_SCENARIOS.items()},
    "baselines": dict(BASELINES),
    "payload": {"payload_grasp": "payload_grasp.yaml", "tool_change": "tool_change.yaml"},
}
#: every run of the reproduction: name -> shipped scenario
RUNS = {name: rel for runs in GROUP_RUNS.values() for name, rel in runs.items()}


def run_scenario(relative: str, *, duration: float | None = None,
                 overrides: Sequence[tuple[str, object]] = ()) -> Scenario:
    """A shipped scenario as the reproduction runs it: ``overrides`` (dotted keys, as --set)
    applied, and with ``duration`` shortened and the events after it dropped."""
    raw = apply_overrides(read_yaml(scenario_path(relative)), list(overrides))
    if duration is not None:
        raw = apply_overrides(raw, [("duration", duration)])
        events = raw.get("plant", {}).get("events", [])
        raw["plant"] = dict(raw.get("plant", {}),
                            events=[ev for ev in events if ev.get("t", 0) <= duration])
    return scenario_from_dict(raw, source=relative)


def reproduce(out: Path | str, *, duration: float | None = None, validate: bool = True,
              say: Callable[[str], None] = print) -> Reproduction:
    """Run, log, validate, time and plot everything; write ``out/report.md``."""
    import time

    t0 = time.perf_counter()
    rep = Reproduction(Path(out), groups={g: list(runs) for g, runs in GROUP_RUNS.items()})
    (rep.out / "logs").mkdir(parents=True, exist_ok=True)
    for name, relative in RUNS.items():
        scn = run_scenario(relative, duration=duration)
        rep.scenarios[name] = scn
        logged = run_and_log(scn, rep.out / "logs" / f"{scn.name}.mcap")
        rep.runs[name] = logged
        m = logged.metrics
        say(f"  {name:<16} {scn.controller.type:<16} {logged.result.status:<7} "
            f"max|e| = ({m.get('max_abs_e_x', float('nan')):.2e}, "
            f"{m.get('max_abs_e_y', float('nan')):.2e}) m")
        if validate:
            assert logged.path is not None  # reproduce always writes a log
            rep.validations[name] = validate_log(logged.path)
            verdict = "ok" if rep.validations[name].ok else "FAIL"
            say(f"  {'':<16} validation: {verdict}")
    say("  timing the control laws ...")
    rep.cost_us, rep.cost_spread = time_laws(rep.scenarios,
                                             {n: r.result for n, r in rep.runs.items()})
    say("  figures ...")
    rep.figures = draw_figures(rep)
    write_report(rep)
    rep.seconds = time.perf_counter() - t0
    return rep


def time_laws(scenarios: dict[str, Scenario], results: dict[str, RunResult], *,
              rounds: int = 5, calls: int = 1000) -> tuple[dict[str, float], dict[str, float]]:
    """us per control-law call for every run, replaying its recorded inputs: the minimum over
    ``rounds`` rounds that visit every law in turn (so a burst of load on a shared machine
    hits them all alike), and the spread (median - min) / min of those rounds."""
    controllers = {n: make_controller(scn) for n, scn in scenarios.items()}
    samples: dict[str, list[float]] = {n: [] for n in controllers}
    for _ in range(rounds):
        for n, controller in controllers.items():
            samples[n].append(controller_call_us(controller, results[n], calls=calls,
                                                 repeats=1))
    best = {n: min(v) for n, v in samples.items()}
    spread = {n: (statistics.median(v) - best[n]) / best[n] for n, v in samples.items()}
    return best, spread
