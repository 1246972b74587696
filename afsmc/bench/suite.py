"""``afsmc bench``: what a closed-loop step, a batch, a sweep, a control law and a log cost.

Everything is measured in one process, as the median of ``repeats`` timings (``perf_counter``),
on the paper scenarios and baselines (Table 1 arm, dt = 0.5 ms, RK4):

- ``bare_mj_step_us``: one bare ``mj_step`` of the arm from Python (RK4, nothing between steps);
- ``closed_loop_step_us[c]``: one step of ``simulate()`` (the compiled engine: sensor read,
  control law kernel, recording into the result arrays, physics), no file, for each of the
  nine laws; ``loop_ratio[c]`` = it / the mean of the bare steps timed just before and
  just after it;
- ``controller_call_us[c]``, ``adaptive_parameters[c]``, ``fuzzy_rules[c]``: the readable law
  alone (``controller.step``, the paper's measure of a law's cost);
- ``batch_step_us``, ``batch_ratio``, ``batch_size``: ``simulate_batch`` of ``batch_size``
  AFSMC (80) runs (each its own arm and nominal model) per arm-step, and / bare step;
- ``sweep_wall_s``, ``sweep_arm_steps_per_s``: ``run_sweep`` of scenarios/sweeps/robustness.yaml
  (200 runs of 5 s) on a LocalCluster of ``sweep_workers`` processes, Dask start included;
- ``logged_step_us``, ``logged_ratio``: a whole AFSMC(80) run plus writing its MCAP log at full
  rate (every data topic one message per control step), per step; the ratio is to a bare step
  timed just before and just after each logged run (as ``loop_ratio``);
- ``mcap_messages_per_s``: messages in that log / the time to write it;
- ``solve_ivp_speedup``: wall time of the 10 s AFSMC(80) paper run through ``scipy.integrate.
  solve_ivp`` (RK45, the closed loop as one ODE on the analytic model) / through ``simulate()``;
  ``solve_ivp_per_period_speedup``: the same against ``simulate()`` on a plant that integrates
  each control period with one solve_ivp call (the closest alternative to our RK4 plant).

Every headline figure keeps its repeats: ``figures[key]`` is its median and spread (min to
max) and ``verdicts`` judges each target against both (``afsmc.bench.figures``: a spread larger
than the distance to the target is ``within noise``, not a pass). Numbers depend on the machine
and its load. Nothing here is a test: CI only runs a smoke version (``quick=True``).
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from afsmc.bench.arms import POSE_SCENARIO, arm_checks, arm_figures, arm_table
from afsmc.bench.figures import MET, NOT_MET, WITHIN_NOISE, Figure, Target, judge
from afsmc.bench.ivp import solve_ivp_closed_loop, solve_ivp_per_period
from afsmc.bench.machine import bench_machine
from afsmc.scenario.shipped import law_scenarios, scenario_path

__all__ = ["LAWS", "LOGGED_CONTROLLER", "TARGETS", "format_table", "run_bench",
           "solve_ivp_closed_loop", "solve_ivp_per_period", "target_checks", "write_json"]

LOGGED_CONTROLLER = "afsmc80"
#: the performance issue's targets: loop_ratio <= 1.5 for AFSMC (80) and <= 2 for every other
#: law, logged_ratio <= 3, batch_ratio <= 0.5 (batch >= 256), the robustness sweep <= 15 s
TARGETS = {"loop_ratio": Target(2.0), "loop_ratio_afsmc80": Target(1.5),
           "logged_ratio": Target(3.0), "batch_ratio": Target(0.5), "sweep_wall_s": Target(15.0),
           "solve_ivp_speedup": Target(10.0, at_most=False)}
BATCH_SIZE = 256
SWEEP_FILE = "sweeps/robustness.yaml"
LAWS = {law: relative.removesuffix(".yaml") for law, relative in law_scenarios().items()}


def _median_time(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _paper_scenario(controller: str, duration: float):
    from afsmc.scenario.files import load_scenario

    return load_scenario(scenario_path(f"{LAWS[controller]}.yaml"), [("duration", duration)])


def bare_mj_step_us(steps: int, repeats: int) -> float:
    """µs per bare mj_step of the paper arm (RK4, dt = 0.5 ms), from a generic state."""
    from afsmc.arm.params import TABLE1_TRUE
    from afsmc.sim.plant import MujocoPlant

    plant = MujocoPlant(TABLE1_TRUE, timestep=5e-4)
    m, d = plant.model, plant.data

    def loop() -> None:
        plant.reset(np.array([0.3, 1.2]), np.zeros(2))
        d.ctrl[:] = (20.0, 5.0)
        for _ in range(steps):
            mujoco.mj_step(m, d)

    return _median_time(loop, repeats) / steps * 1e6


def closed_loop_step_us(scn, repeats: int) -> tuple[float, Any]:
    """µs per control step of ``simulate()`` (the model build is outside the timing)."""
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    times, result = [], None
    for _ in range(repeats):
        setup = build(scn)
        kwargs = setup.simulate_kwargs()
        t0 = time.perf_counter()
        result = simulate(**kwargs)
        times.append(time.perf_counter() - t0)
        if result.status != "ok":
            raise RuntimeError(f"{scn.name}: {result.message}")
    assert result is not None
    return float(np.median(times)) / (result.steps - 1) * 1e6, result


def logged_run(scn, repeats: int, *, bare_steps: int) -> tuple[Figure, Figure, float, int]:
    """(µs per step of run + full-rate log, its ratio to the mean of the bare mj_steps timed
    just before and just after it (as the loop ratios), seconds to write the log (median),
    messages in it) over ``repeats``."""
    from mcap.reader import make_reader

    from afsmc.log.logged_run import run_and_log

    totals, bare, writes, messages = [], [], [], 0
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mcap"
        after = bare_mj_step_us(bare_steps, 1)
        for _ in range(repeats):
            before = after
            t0 = time.perf_counter()
            logged = run_and_log(scn, out)
            totals.append(time.perf_counter() - t0)
            writes.append(logged.write_seconds)
            after = bare_mj_step_us(bare_steps, 1)
            bare.append(0.5 * (before + after))
        with out.open("rb") as f:
            summary = make_reader(f).get_summary()
            assert summary is not None and summary.statistics is not None
            messages = int(summary.statistics.message_count)
        steps = logged.result.steps - 1
    per_step = np.array(totals) / steps * 1e6
    return (Figure.of(per_step), Figure.of(per_step / np.array(bare)),
            float(np.median(writes)), messages)


def batch_step_us(scn, size: int) -> float:
    """µs per arm-step of ``simulate_batch`` (metrics record) of ``size`` runs of ``scn``, each
    with its own nominal m1 and true m2 (seeded), from the built setups to the results."""
    from afsmc.scenario.build import build
    from afsmc.sim.batch import simulate_batch

    rng = np.random.default_rng(0)
    runs = []
    for _ in range(size):
        member = scn.model_copy(update={
            "nominal": scn.nominal.model_copy(update={"m1": float(rng.uniform(4.0, 6.0))}),
            "plant": scn.plant.model_copy(update={"m2": float(rng.uniform(3.2, 4.8))})})
        runs.append(build(member).simulate_kwargs())
    t0 = time.perf_counter()
    results = simulate_batch(runs, full=False)
    seconds = time.perf_counter() - t0
    if any(r.status != "ok" for r in results):
        raise RuntimeError(f"{scn.name}: a batch member failed")
    return seconds / (size * (results[0].steps - 1)) * 1e6


def sweep_throughput(*, workers: int, quick: bool, repeats: int = 1) -> dict[str, Any]:
    """Wall time (median and spread over ``repeats``, each with its own Dask cluster) and
    arm-steps per second of ``run_sweep`` over the robustness sweep."""
    from afsmc.sweep.execute import run_sweep
    from afsmc.sweep.file import expand, load_sweep

    samples = list(expand(*load_sweep(scenario_path(SWEEP_FILE))))
    if quick:
        samples = samples[::50]
        for s in samples:
            s.scenario["duration"] = 0.1
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rows, _ = run_sweep(samples, workers=0 if quick else workers)
        walls.append(time.perf_counter() - t0)
    wall = Figure.of(walls)
    steps = sum(round(s.scenario["duration"] / s.scenario.get("dt", 5e-4)) for s in samples)
    return {"sweep_runs": len(rows), "sweep_wall_s": wall.median, "sweep_wall": wall,
            "sweep_arm_steps_per_s": steps / wall.median,
            "sweep_ok": sum(r["status"] == "ok" for r in rows)}


def run_bench(*, quick: bool = False, controllers: tuple[str, ...] | None = None,
              ivp_budget_s: float = 60.0, sweep_workers: int = 2,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """All measurements as one JSON-ready dict. ``quick``: short runs (a smoke test).
    ``ivp_budget_s``: wall-time budget of the solve_ivp run (see ``solve_ivp_closed_loop``)."""
    from afsmc.bench.cost import controller_call_us
    from afsmc.scenario.build import build

    say = progress or (lambda _msg: None)
    names = controllers or tuple(LAWS)
    loop_duration, repeats = (0.2, 1) if quick else (2.0, 9)
    say("warm-up")  # the first seconds of a process run up to 2x slower (clocks, caches)
    closed_loop_step_us(_paper_scenario(LOGGED_CONTROLLER, 0.1 if quick else 3.0), 1)
    # the machine's speed drifts (a shared VM: +-30 % over seconds), so every repeat times the
    # bare step between every two timings; each ratio is to the bare steps on either side
    scenarios = {name: _paper_scenario(name, loop_duration) for name in names}
    batch_scn = _paper_scenario(LOGGED_CONTROLLER, 0.05 if quick else 1.0)
    size = 8 if quick else BATCH_SIZE
    batch_step_us(batch_scn, size)  # compiles the batch model of this size once (cached)
    bare_steps = 500 if quick else 4000
    bare_us: list[float] = [bare_mj_step_us(bare_steps, 1)]
    batch_us: list[float] = []
    step_us: dict[str, list[float]] = {name: [] for name in names}
    ratios: dict[str, list[float]] = {name: [] for name in [*names, "batch"]}
    results = {}

    def bracketed(name: str, us: float, steps: int = bare_steps) -> None:
        """A ratio to the mean of the bare steps timed just before and just after: the VM's
        speed drifts within seconds, and a bare step on one side only reads that drift."""
        bare_us.append(bare_mj_step_us(steps, 1))
        ratios[name].append(us / (0.5 * (bare_us[-2] + bare_us[-1])))

    for r in range(repeats):
        say(f"bare mj_step, closed loops and a batch, repeat {r + 1} of {repeats}")
        for name in names:
            us, results[name] = closed_loop_step_us(scenarios[name], 1)
            step_us[name].append(us)
            bracketed(name, us)
        batch_us.append(batch_step_us(batch_scn, size))
        # the batch (512,000 arm-steps, about 3 s) against bare steps of a quarter of its
        # length on either side, so that both average the VM's speed over similar spans
        bracketed("batch", batch_us[-1], steps=bare_steps if quick else 60_000)
    bare = float(np.median(bare_us))
    figures: dict[str, Figure] = {"bare_mj_step_us": Figure.of(bare_us),
                                  "batch_ratio": Figure.of(ratios["batch"])}
    out: dict[str, Any] = {
        "machine": bench_machine(),
        "quick": quick,
        "repeats": repeats,
        "bare_mj_step_us": bare,
        "closed_loop_step_us": {}, "loop_ratio": {}, "engine": {}, "controller_call_us": {},
        "adaptive_parameters": {}, "fuzzy_rules": {},
        "batch_size": size,
        "batch_step_us": float(np.median(batch_us)),
        "batch_ratio": figures["batch_ratio"].median,
    }
    for name in names:
        say(f"control law {name}")
        controller = build(scenarios[name]).controller
        out["closed_loop_step_us"][name] = float(np.median(step_us[name]))
        figures[f"loop_ratio[{name}]"] = Figure.of(ratios[name])
        out["loop_ratio"][name] = figures[f"loop_ratio[{name}]"].median
        out["engine"][name] = results[name].info.get("engine")
        out["controller_call_us"][name] = controller_call_us(
            controller, results[name], calls=200 if quick else 2000, repeats=repeats)
        out["adaptive_parameters"][name] = controller.adaptive_parameters
        out["fuzzy_rules"][name] = controller.fuzzy_rules

    say("sweep")
    sweep = sweep_throughput(workers=sweep_workers, quick=quick, repeats=1 if quick else 3)
    figures["sweep_wall_s"] = sweep.pop("sweep_wall")
    out.update(sweep)
    out["sweep_workers"] = 0 if quick else sweep_workers

    say("logged run")
    scn = _paper_scenario(LOGGED_CONTROLLER, 0.2 if quick else 10.0)
    logged_us, logged_ratio, write_s, messages = logged_run(
        scn, 1 if quick else 7, bare_steps=500 if quick else 4000)
    figures["logged_step_us"], figures["logged_ratio"] = logged_us, logged_ratio
    out["logged_step_us"] = logged_us.median
    out["logged_ratio"] = logged_ratio.median
    out["logged_controller"] = LOGGED_CONTROLLER
    out["mcap_messages"] = messages
    out["mcap_write_s"] = write_s
    out["mcap_messages_per_s"] = messages / write_s

    say("the spatial arms")
    out["arms"], arm_figs = arm_figures(quick=quick, repeats=repeats, say=say)
    figures.update(arm_figs)
    say("the spatial arms' pose tasks")
    out["poses"], pose_figs = arm_figures(quick=quick, repeats=repeats, say=say,
                                          scenarios=POSE_SCENARIO, label="_pose")
    figures.update(pose_figs)

    say("solve_ivp")
    scn = _paper_scenario(LOGGED_CONTROLLER, 0.05 if quick else 10.0)
    ours_s = [_median_time(lambda: closed_loop_step_us(scn, 1), 1) for _ in
              range(1 if quick else 3)]
    ours = float(np.median(ours_s))
    ivp = solve_ivp_closed_loop(scn, budget_s=ivp_budget_s)
    # one solve_ivp run (it takes its whole budget), over each repeat of ours
    figures["solve_ivp_speedup"] = Figure.of(ivp["seconds"] / np.array(ours_s))
    out["simulate_s"] = ours
    out["solve_ivp_s"] = ivp["seconds"]
    out["solve_ivp_finished"] = ivp["finished"]
    out["solve_ivp_t_reached"] = ivp["t_reached"]
    out["solve_ivp_rhs_evaluations"] = ivp["nfev"]
    # unfinished within the budget: solve_ivp needs more than the budget, so budget / ours is
    # a lower bound of the speedup; the extrapolation assumes it keeps its pace
    out["solve_ivp_speedup"] = ivp["seconds"] / ours
    out["solve_ivp_speedup_is_lower_bound"] = not ivp["finished"]
    out["solve_ivp_speedup_extrapolated"] = (
        ivp["seconds"] * scn.duration / max(ivp["t_reached"], 1e-12) / ours)
    say("solve_ivp per control period")
    zoh = solve_ivp_per_period(scn)
    out["solve_ivp_per_period_s"] = zoh["seconds"]
    out["solve_ivp_per_period_rhs_evaluations"] = zoh["nfev"]
    out["solve_ivp_per_period_speedup"] = zoh["seconds"] / ours
    out["targets"] = {key: str(value) for key, value in TARGETS.items()}
    out["figures"] = {key: f.as_dict() for key, f in figures.items()}
    out["verdicts"] = target_checks(out)
    out["met"] = {name: verdict == MET for name, verdict in out["verdicts"].items()}
    return out


def _worst(verdicts: list[str]) -> str:
    return next((v for v in (NOT_MET, WITHIN_NOISE) if v in verdicts), MET)


def target_checks(res: dict[str, Any]) -> dict[str, str]:
    """Each target of the performance issue judged on its figure's median and spread:
    ``met``, ``NOT met`` or ``within noise`` (``afsmc.bench.figures.judge``). A quick run, a
    batch under 256 or a sweep under 200 runs measures nothing real: NOT met."""
    fig = {key: Figure.from_dict(d) for key, d in res["figures"].items()}
    mine = f"loop_ratio[{LOGGED_CONTROLLER}]"
    laws = {f"loop_ratio[{name}]" for name in res["closed_loop_step_us"]}  # the paper arm's
    others = [judge(f, TARGETS["loop_ratio"]) for k, f in fig.items() if k in laws and k != mine]
    real_batch = res["batch_size"] >= BATCH_SIZE
    real_sweep = res["sweep_runs"] >= 200
    return {
        f"{mine} {TARGETS['loop_ratio_afsmc80']}":
            judge(fig[mine], TARGETS["loop_ratio_afsmc80"]) if mine in fig else NOT_MET,
        f"loop_ratio[every other law] {TARGETS['loop_ratio']}": _worst(others),
        f"logged_ratio {TARGETS['logged_ratio']}":
            judge(fig["logged_ratio"], TARGETS["logged_ratio"]),
        f"batch_ratio (batch {res['batch_size']}) {TARGETS['batch_ratio']}":
            judge(fig["batch_ratio"], TARGETS["batch_ratio"]) if real_batch else NOT_MET,
        f"robustness sweep wall ({res['sweep_runs']} runs) {TARGETS['sweep_wall_s']} s":
            judge(fig["sweep_wall_s"], TARGETS["sweep_wall_s"]) if real_sweep else NOT_MET,
        f"solve_ivp_speedup {TARGETS['solve_ivp_speedup']}":
            judge(fig["solve_ivp_speedup"], TARGETS["solve_ivp_speedup"]),
        **arm_checks(res),
    }


def format_table(res: dict[str, Any]) -> str:
    """The benchmark as a Markdown table (what ``afsmc bench`` prints and the README shows)."""
    from afsmc.tables import markdown_table

    fig = {key: Figure.from_dict(d) for key, d in res["figures"].items()}
    rows = [[name, f"{res['closed_loop_step_us'][name]:.2f}", fig[f"loop_ratio[{name}]"].text(),
             f"{res['controller_call_us'][name]:.1f}", res["adaptive_parameters"][name],
             res["fuzzy_rules"][name]] for name in res["closed_loop_step_us"]]
    table = markdown_table(["controller", "closed-loop step (µs)", "loop_ratio (spread)",
                            "readable law (µs/call)", "adaptive parameters", "fuzzy rules"],
                           rows)
    lines = [
        f"bare mj_step (RK4): {fig['bare_mj_step_us'].text()} µs "
        f"(load average {res['machine'].get('load_average')})",
        "",
        table,
        "",
        f"batch of {res['batch_size']} AFSMC (80) runs: {res['batch_step_us']:.2f} µs per "
        f"arm-step, batch_ratio {fig['batch_ratio'].text()}",
        f"sweep ({res['sweep_runs']} runs, {res['sweep_workers']} workers): "
        f"{fig['sweep_wall_s'].text('.1f')} s, {res['sweep_arm_steps_per_s']:,.0f} arm-steps/s",
        f"logged run ({res['logged_controller']}, every topic at full rate): "
        f"{fig['logged_step_us'].text('.1f')} µs/step, logged_ratio {fig['logged_ratio'].text()}",
        f"MCAP: {res['mcap_messages']} messages in {res['mcap_write_s']:.2f} s = "
        f"{res['mcap_messages_per_s']:,.0f} messages/s",
        ivp_line(res),
        "solve_ivp once per control period (the same zero-order-hold loop, RK45 instead of "
        f"RK4): {res['solve_ivp_per_period_s']:.2f} s "
        f"({res['solve_ivp_per_period_rhs_evaluations']} rhs calls): simulate() is "
        f"{res['solve_ivp_per_period_speedup']:.1f} times faster",
        "", "the spatial arms (AFSMC (80), each ratio to that arm's bare mj_step):", "",
        arm_table(res), "",
        *(f"{verdict:<12}  {name}" for name, verdict in res["verdicts"].items()),
    ]
    return "\n".join(lines)


def ivp_line(res: dict[str, Any]) -> str:
    """The solve_ivp comparison in one line (finished, or stopped at its time budget)."""
    if res["solve_ivp_finished"]:
        return (f"solve_ivp (RK45, rtol 1e-6): {res['solve_ivp_s']:.2f} s "
                f"({res['solve_ivp_rhs_evaluations']} rhs calls) vs simulate() "
                f"{res['simulate_s']:.2f} s: speedup {res['solve_ivp_speedup']:.1f}")
    return (f"solve_ivp (RK45, rtol 1e-6) reached t = {res['solve_ivp_t_reached']:.3f} s of the "
            f"run in {res['solve_ivp_s']:.1f} s ({res['solve_ivp_rhs_evaluations']} rhs calls; "
            f"sgn(s) makes the ODE discontinuous) vs simulate() {res['simulate_s']:.2f} s for all "
            f"of it: speedup >= {res['solve_ivp_speedup']:.0f}, about "
            f"{res['solve_ivp_speedup_extrapolated']:.0f} at its pace")


def write_json(res: dict[str, Any], path: Path | str) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(res, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    return p
