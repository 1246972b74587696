"""``afsmc bench``: what a closed-loop step, a control law and a log cost, side by side.

Everything is measured in one process, as the median of ``repeats`` timings (``perf_counter``),
on the paper scenarios (Table 1 arm, dt = 0.5 ms, RK4):

- ``bare_mj_step_us``: one bare ``mj_step`` of the arm (RK4, no Python work between steps);
- ``closed_loop_step_us[c]``: one step of ``simulate()`` (sensor read, control law, recording
  into the result arrays, physics), no file; ``loop_ratio[c]`` = it / bare step;
- ``controller_call_us[c]``, ``adaptive_parameters[c]``, ``fuzzy_rules[c]``: the law alone;
- ``logged_step_us``, ``logged_ratio``: a whole AFSMC(80) run plus writing its MCAP log at full
  rate (every data topic one message per control step), per step;
- ``mcap_messages_per_s``: messages in that log / the time to write it;
- ``solve_ivp_speedup``: wall time of the 10 s AFSMC(80) paper run through ``scipy.integrate.
  solve_ivp`` (RK45, the closed loop as one ODE on the analytic model) / through ``simulate()``;
  ``solve_ivp_per_period_speedup``: the same against the sampled-data loop with one solve_ivp
  call per control period (the closest alternative to what ``simulate()`` does).

Numbers depend on the machine and its load; the ``targets`` of the performance issue are
printed beside them. Nothing here is a test: CI only runs a smoke version (``quick=True``).
"""

from __future__ import annotations

import json
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from afsmc import __version__
from afsmc.scenario.shipped import PAPER_STEPS, scenario_path

__all__ = ["LOGGED_CONTROLLER", "TARGETS", "format_table", "run_bench", "solve_ivp_closed_loop",
           "solve_ivp_per_period", "write_json"]

LOGGED_CONTROLLER = "afsmc80"
TARGETS = {"loop_ratio": 2.0, "logged_ratio": 4.0, "solve_ivp_speedup": 10.0}


def _median_time(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _paper_scenario(controller: str, duration: float):
    from afsmc.scenario.files import load_scenario

    name = next(s for s in PAPER_STEPS if s.endswith(f"_{controller}"))
    return load_scenario(scenario_path(f"paper/{name}.yaml"), [("duration", duration)])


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
    from afsmc.sim.runner import simulate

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


def logged_run(scn, repeats: int) -> tuple[float, float, int]:
    """(µs per step of run + full-rate log, seconds to write the log, messages in it)."""
    from mcap.reader import make_reader

    from afsmc.study.logged_run import run_and_log

    totals, writes, messages = [], [], 0
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mcap"
        for _ in range(repeats):
            t0 = time.perf_counter()
            logged = run_and_log(scn, out)
            totals.append(time.perf_counter() - t0)
            writes.append(logged.write_seconds)
        with out.open("rb") as f:
            summary = make_reader(f).get_summary()
            assert summary is not None and summary.statistics is not None
            messages = int(summary.statistics.message_count)
        steps = logged.result.steps - 1
    return float(np.median(totals)) / steps * 1e6, float(np.median(writes)), messages


class _OverBudget(Exception):
    pass


def solve_ivp_closed_loop(scn, *, rtol: float = 1e-6, atol: float = 1e-9,
                          budget_s: float | None = None) -> dict[str, Any]:
    """The same closed loop as one continuous ODE y = (q, qd, state), integrated by
    ``scipy.integrate.solve_ivp`` (RK45) on the analytic model: the controller is evaluated
    inside the right-hand side, the disturbance is the scenario's sine.

    A sgn(s) law makes this ODE discontinuous on s = 0 (a Filippov system): RK45 keeps
    rejecting steps across the switching surface and crawls. ``budget_s`` stops it after that
    many seconds of wall time. Returns {finished, t_reached, seconds, nfev, q_end, sol}.
    """
    from scipy.integrate import solve_ivp

    from afsmc.arm import kinematics as kin
    from afsmc.scenario.build import build
    from afsmc.sim.plant import AnalyticPlant

    setup = build(scn)
    ctrl, traj, arm = setup.controller, setup.trajectory, setup.plant.true_params
    accel = AnalyticPlant(arm, timestep=scn.dt).acceleration  # eq. (1), true parameters
    if [d.type for d in scn.disturbance] != ["sine"]:
        raise ValueError("solve_ivp_closed_loop: the disturbance must be one sine (the paper's)")
    amp = np.asarray(scn.disturbance[0].amplitude, dtype=float)
    omega = float(scn.disturbance[0].omega)
    ns = ctrl.state.size

    reached = [0.0, 0]
    t0 = time.perf_counter()

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        reached[0], reached[1] = max(reached[0], t), reached[1] + 1
        if budget_s is not None and time.perf_counter() - t0 > budget_s:
            raise _OverBudget
        q, qd = y[0:2], y[2:4]
        ctrl.state = y[4:]
        x_d, xd_d, xdd_d = (a[0] for a in traj.sample(np.array([t])))
        J_true = kin.jacobian(q, arm)
        model = ctrl.model(q, qd)
        sl = ctrl.sliding(model, kin.tip_position(q, arm), J_true @ qd, x_d, xd_d, xdd_d)
        F, _ = ctrl.force(sl, model)
        tau = model.J.T @ F + J_true.T @ (-amp * np.sin(omega * t))
        return np.concatenate([qd, accel(q, qd, tau), ctrl.rate(sl) if ns else np.zeros(0)])

    y0 = np.concatenate([setup.q0, setup.qd0, ctrl.state])
    try:
        sol = solve_ivp(rhs, (0.0, scn.duration), y0, method="RK45", rtol=rtol, atol=atol)
    except _OverBudget:
        return {"finished": False, "t_reached": reached[0], "nfev": reached[1],
                "seconds": time.perf_counter() - t0, "q_end": None, "sol": None}
    return {"finished": sol.status == 0, "t_reached": float(sol.t[-1]), "nfev": int(sol.nfev),
            "seconds": time.perf_counter() - t0, "q_end": sol.y[0:2, -1], "sol": sol}


def solve_ivp_per_period(scn) -> dict[str, Any]:
    """The same sampled-data loop as ``simulate()`` (zero-order hold on tau and the disturbance
    over each control period, the tip measured on the true arm), with the plant integrated by
    one ``solve_ivp`` (RK45, rtol 1e-6) call per period on the analytic model instead of RK4.
    Returns {seconds, nfev, q}: q (N, 2) is the joint trajectory at the control instants."""
    from scipy.integrate import solve_ivp

    from afsmc.arm import kinematics as kin
    from afsmc.scenario.build import build
    from afsmc.sim.plant import AnalyticPlant

    setup = build(scn)
    ctrl, traj, arm = setup.controller, setup.trajectory, setup.plant.true_params
    accel = AnalyticPlant(arm, timestep=scn.dt).acceleration  # eq. (1), true parameters
    n = round(scn.duration / scn.dt) + 1
    ts = np.arange(n) * scn.dt
    x_des, xd_des, xdd_des = traj.sample(ts)
    F_ext = -np.asarray(setup.T_dX)

    def rhs(_t: float, y: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return np.concatenate([y[2:], accel(y[:2], y[2:], tau)])

    t0 = time.perf_counter()
    ctrl.reset()
    q, qd = setup.q0.copy(), setup.qd0.copy()
    qs, nfev = np.zeros((n, 2)), 0
    qs[0] = q
    for k in range(n - 1):
        J = kin.jacobian(q, arm)
        out = ctrl.step(q=q, qd=qd, x=kin.tip_position(q, arm), xd=J @ qd, x_des=x_des[k],
                        xd_des=xd_des[k], xdd_des=xdd_des[k])
        tau = out.tau + J.T @ F_ext[k]
        sol = solve_ivp(rhs, (ts[k], ts[k + 1]), np.concatenate([q, qd]), args=(tau,),
                        method="RK45", rtol=1e-6, atol=1e-9)
        nfev += int(sol.nfev)
        q, qd = sol.y[:2, -1], sol.y[2:, -1]
        qs[k + 1] = q
    return {"seconds": time.perf_counter() - t0, "nfev": nfev, "q": qs}


def run_bench(*, quick: bool = False, controllers: tuple[str, ...] | None = None,
              ivp_budget_s: float = 60.0,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """All measurements as one JSON-ready dict. ``quick``: short runs (a smoke test).
    ``ivp_budget_s``: wall-time budget of the solve_ivp run (see ``solve_ivp_closed_loop``)."""
    from afsmc.scenario.build import build
    from afsmc.study.cost import controller_call_us

    say = progress or (lambda _msg: None)
    names = controllers or tuple(s.split("_", 2)[-1] for s in PAPER_STEPS)
    loop_duration, repeats = (0.2, 1) if quick else (2.0, 5)
    say("warm-up")  # the first seconds of a process run up to 2x slower (clocks, caches)
    closed_loop_step_us(_paper_scenario(LOGGED_CONTROLLER, 0.1 if quick else 3.0), 1)
    # the machine's speed drifts (a shared VM: +-30 % over seconds), so every repeat times the
    # bare step and each closed loop back to back, and the ratio is taken within a repeat
    scenarios = {name: _paper_scenario(name, loop_duration) for name in names}
    bare_us: list[float] = []
    step_us: dict[str, list[float]] = {name: [] for name in names}
    results = {}
    for r in range(repeats):
        say(f"bare mj_step and closed loops, repeat {r + 1} of {repeats}")
        bare_us.append(bare_mj_step_us(500 if quick else 4000, 1))
        for name in names:
            us, results[name] = closed_loop_step_us(scenarios[name], 1)
            step_us[name].append(us)
    bare = float(np.median(bare_us))
    out: dict[str, Any] = {
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine(),
                    "mujoco": mujoco.__version__, "numpy": np.__version__,
                    "afsmc": __version__},
        "quick": quick,
        "repeats": repeats,
        "bare_mj_step_us": bare,
        "closed_loop_step_us": {}, "loop_ratio": {}, "controller_call_us": {},
        "adaptive_parameters": {}, "fuzzy_rules": {},
    }
    for name in names:
        say(f"control law {name}")
        controller = build(scenarios[name]).controller
        out["closed_loop_step_us"][name] = float(np.median(step_us[name]))
        out["loop_ratio"][name] = float(np.median(np.divide(step_us[name], bare_us)))
        out["controller_call_us"][name] = controller_call_us(
            controller, results[name], calls=200 if quick else 2000, repeats=repeats)
        out["adaptive_parameters"][name] = controller.adaptive_parameters
        out["fuzzy_rules"][name] = controller.fuzzy_rules

    say("logged run")
    scn = _paper_scenario(LOGGED_CONTROLLER, 0.2 if quick else 10.0)
    logged_us, write_s, messages = logged_run(scn, 1 if quick else 3)
    out["logged_step_us"] = logged_us
    out["logged_ratio"] = logged_us / bare
    out["logged_controller"] = LOGGED_CONTROLLER
    out["mcap_messages"] = messages
    out["mcap_write_s"] = write_s
    out["mcap_messages_per_s"] = messages / write_s

    say("solve_ivp")
    scn = _paper_scenario(LOGGED_CONTROLLER, 0.05 if quick else 10.0)
    ours = _median_time(lambda: closed_loop_step_us(scn, 1), 1 if quick else 3)
    ivp = solve_ivp_closed_loop(scn, budget_s=ivp_budget_s)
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
    out["targets"] = {"loop_ratio": f"<= {TARGETS['loop_ratio']} (afsmc80)",
                      "logged_ratio": f"<= {TARGETS['logged_ratio']}",
                      "solve_ivp_speedup": f">= {TARGETS['solve_ivp_speedup']}"}
    return out


def format_table(res: dict[str, Any]) -> str:
    """The benchmark as a Markdown table (what ``afsmc bench`` prints and the README shows)."""
    from afsmc.tables import markdown_table

    rows = [[name, f"{res['closed_loop_step_us'][name]:.1f}", f"{res['loop_ratio'][name]:.2f}",
             f"{res['controller_call_us'][name]:.1f}", res["adaptive_parameters"][name],
             res["fuzzy_rules"][name]] for name in res["closed_loop_step_us"]]
    table = markdown_table(["controller", "closed-loop step (µs)", "loop_ratio",
                            "control law (µs/call)", "adaptive parameters", "fuzzy rules"], rows)
    met = {
        "loop_ratio": res["loop_ratio"].get(LOGGED_CONTROLLER, float("nan"))
        <= TARGETS["loop_ratio"],
        "logged_ratio": res["logged_ratio"] <= TARGETS["logged_ratio"],
        "solve_ivp_speedup": res["solve_ivp_speedup"] >= TARGETS["solve_ivp_speedup"],
    }

    def mark(key: str) -> str:
        return "met" if met[key] else "NOT met"

    lines = [
        f"bare mj_step (RK4): {res['bare_mj_step_us']:.2f} µs",
        "",
        table,
        "",
        f"logged run ({res['logged_controller']}, every topic at full rate): "
        f"{res['logged_step_us']:.1f} µs/step, logged_ratio {res['logged_ratio']:.2f} "
        f"(target <= {TARGETS['logged_ratio']}: {mark('logged_ratio')})",
        f"MCAP: {res['mcap_messages']} messages in {res['mcap_write_s']:.2f} s = "
        f"{res['mcap_messages_per_s']:,.0f} messages/s",
        ivp_line(res),
        "solve_ivp once per control period (the same zero-order-hold loop, RK45 instead of "
        f"RK4): {res['solve_ivp_per_period_s']:.2f} s "
        f"({res['solve_ivp_per_period_rhs_evaluations']} rhs calls): simulate() is "
        f"{res['solve_ivp_per_period_speedup']:.1f} times faster",
        f"loop_ratio of {LOGGED_CONTROLLER}: target <= {TARGETS['loop_ratio']}: "
        f"{mark('loop_ratio')}",
    ]
    return "\n".join(lines)


def ivp_line(res: dict[str, Any]) -> str:
    """The solve_ivp comparison in one line (finished, or stopped at its time budget)."""
    ok = res["solve_ivp_speedup"] >= TARGETS["solve_ivp_speedup"]
    verdict = f"target >= {TARGETS['solve_ivp_speedup']}: {'met' if ok else 'NOT met'}"
    if res["solve_ivp_finished"]:
        return (f"solve_ivp (RK45, rtol 1e-6): {res['solve_ivp_s']:.2f} s "
                f"({res['solve_ivp_rhs_evaluations']} rhs calls) vs simulate() "
                f"{res['simulate_s']:.2f} s: speedup {res['solve_ivp_speedup']:.1f} ({verdict})")
    return (f"solve_ivp (RK45, rtol 1e-6) reached t = {res['solve_ivp_t_reached']:.3f} s of the "
            f"run in {res['solve_ivp_s']:.1f} s ({res['solve_ivp_rhs_evaluations']} rhs calls; "
            f"sgn(s) makes the ODE discontinuous) vs simulate() {res['simulate_s']:.2f} s for all "
            f"of it: speedup >= {res['solve_ivp_speedup']:.0f}, about "
            f"{res['solve_ivp_speedup_extrapolated']:.0f} at its pace ({verdict})")


def write_json(res: dict[str, Any], path: Path | str) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(res, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    return p
