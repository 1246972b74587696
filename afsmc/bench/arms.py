"""The engine's figures on the spatial arms (puma560, ur5e), part of ``afsmc bench``.

Per arm, each ratio to that arm's own bare ``mj_step`` (its shipped MJCF, RK4 at 0.5 ms, timed
just before and just after, as the paper arm's ratios are):

- ``loop_ratio``: a control step of the compiled closed loop (AFSMC (80), the arm's shipped
  scenario, the model build outside the timing);
- ``batch_ratio``: an arm-step of a batch of ``ARM_BATCH`` runs of it (each its own nominal
  mass scale and payload), from the built runs to the results, metrics record;
- ``logged_ratio``: a control step of ``run_and_log`` of the shipped scenario (4 s: the run,
  its checks and a full-rate log).

Targets (``ARM_TARGETS``): loop_ratio <= 1.5, batch_ratio <= 0.5, logged_ratio <= 3. The same
figures of each arm's pose task (``POSE_SCENARIO``, m = 6) stand beside them, without targets.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from afsmc.bench.figures import Figure, Target, judge

__all__ = ["ARM_BATCH", "ARM_SCENARIO", "ARM_TARGETS", "POSE_SCENARIO", "arm_checks",
           "arm_figures", "arm_table"]

ARM_SCENARIO = {"puma560": "arms/puma_circle.yaml", "ur5e": "arms/ur5e_grasp.yaml"}
POSE_SCENARIO = {"puma560": "arms/puma_pose.yaml", "ur5e": "arms/ur5e_pose.yaml"}
ARM_TARGETS = {"loop_ratio": Target(1.5), "batch_ratio": Target(0.5),
               "logged_ratio": Target(3.0)}
ARM_BATCH = 64


def _scenario(arm: str, duration: float | None, *, relative: str | None = None,
              **nominal: float):
    from afsmc.scenario.files import read_yaml
    from afsmc.scenario.schema import validate_scenario
    from afsmc.scenario.shipped import scenario_path

    raw = read_yaml(scenario_path(relative or ARM_SCENARIO[arm]))
    raw["duration"] = duration or raw["duration"]
    raw["plant"]["events"] = [ev for ev in raw["plant"].get("events", [])
                              if ev["t"] < raw["duration"]]
    raw["nominal"] = {**raw.get("nominal", {}), **nominal}
    return validate_scenario(raw)


def bare_arm_step_us(arm: str, steps: int) -> float:
    """µs per bare mj_step of the arm's shipped model from a generic state."""
    from afsmc.arm.chain import arm_source, load_arm

    m, chain = load_arm(arm_source(arm))
    d = mujoco.MjData(m)
    d.qpos[chain.qpos] = 0.3
    mujoco.mj_forward(m, d)
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return (time.perf_counter() - t0) / steps * 1e6


def _loop_us(scn) -> float:
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    run = build(scn).simulate_kwargs()
    t0 = time.perf_counter()
    r = simulate(**run, engine="compiled")
    if r.status != "ok":
        raise RuntimeError(f"{scn.name}: {r.message}")
    return (time.perf_counter() - t0) / (r.steps - 1) * 1e6


def _batch_us(arm: str, duration: float, size: int, relative: str | None = None) -> float:
    from afsmc.scenario.build import build
    from afsmc.sim.batch import simulate_batch

    rng = np.random.default_rng(0)
    runs = [build(_scenario(arm, duration, relative=relative,
                            mass_scale=float(rng.uniform(0.8, 1.2)))).simulate_kwargs()
            for _ in range(size)]
    t0 = time.perf_counter()
    results = simulate_batch(runs, full=False)
    seconds = time.perf_counter() - t0
    if any(r.status != "ok" for r in results):
        raise RuntimeError(f"{arm}: a batch member failed")
    return seconds / (size * (results[0].steps - 1)) * 1e6


def _logged_us(scn) -> float:
    from afsmc.log.logged_run import run_and_log

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        logged = run_and_log(scn, Path(tmp) / "bench.mcap")
        return (time.perf_counter() - t0) / (logged.result.steps - 1) * 1e6


def arm_figures(*, quick: bool = False, repeats: int = 5, arms=tuple(ARM_SCENARIO),
                say=lambda _msg: None, scenarios: dict[str, str] = ARM_SCENARIO, label: str = ""
                ) -> tuple[dict[str, Any], dict[str, Figure]]:
    """(per arm: bare, loop, batch and logged µs (medians); figures of the ratios), of the
    arms' ``scenarios`` (``POSE_SCENARIO``: their pose tasks; ``label`` their figures' tag)."""
    duration, batch_duration = (0.2, 0.05) if quick else (2.0, 1.0)
    size = 4 if quick else ARM_BATCH
    bare_steps = 500 if quick else 4000
    out: dict[str, Any] = {}
    figures: dict[str, Figure] = {}
    for arm in arms:
        relative = scenarios[arm]
        scn = _scenario(arm, duration, relative=relative)
        logged_scn = _scenario(arm, 0.2 if quick else None, relative=relative)  # shipped, 4 s
        _loop_us(scn)  # compiles (or loads) the kernels outside the timing
        _batch_us(arm, 0.02, 2, relative)
        times: dict[str, list[float]] = {"bare": [bare_arm_step_us(arm, bare_steps)]}
        ratios: dict[str, list[float]] = {k: [] for k in ARM_TARGETS}
        for r in range(1 if quick else repeats):
            say(f"arm {arm}: closed loop, batch of {size}, logged run, repeat {r + 1}")
            for key in ARM_TARGETS:
                us = (_loop_us(scn) if key == "loop_ratio" else _logged_us(logged_scn)
                      if key == "logged_ratio" else _batch_us(arm, batch_duration, size,
                                                              relative))
                times.setdefault(key, []).append(us)
                times["bare"].append(bare_arm_step_us(arm, bare_steps))
                ratios[key].append(us / (0.5 * (times["bare"][-2] + times["bare"][-1])))
        out[arm] = {"bare_mj_step_us": float(np.median(times["bare"])), "batch_size": size,
                    **{key.replace("ratio", "step_us"): float(np.median(times[key]))
                       for key in ARM_TARGETS}}
        for key in ARM_TARGETS:
            figures[f"{key}[{arm}{label}]"] = Figure.of(ratios[key])
            out[arm][key] = figures[f"{key}[{arm}{label}]"].median
    return out, figures


def arm_checks(res: dict[str, Any]) -> dict[str, str]:
    """Each arm target judged on its figure (a quick run or a batch under ARM_BATCH measures
    nothing real: NOT met)."""
    fig = {key: Figure.from_dict(d) for key, d in res["figures"].items()}
    out = {}
    for arm, row in res.get("arms", {}).items():
        for key, target in ARM_TARGETS.items():
            real = not res["quick"] and (key != "batch_ratio" or row["batch_size"] >= ARM_BATCH)
            out[f"{arm} {key} {target}"] = judge(fig[f"{key}[{arm}]"], target) if real \
                else "NOT met"
    return out


def arm_table(res: dict[str, Any]) -> str:
    """The arms' figures as a Markdown table (their pose tasks' rows after them)."""
    from afsmc.tables import markdown_table

    fig = {key: Figure.from_dict(d) for key, d in res["figures"].items()}
    rows = [[f"{arm}{tag.replace('_', ' ')}", f"{row['bare_mj_step_us']:.1f}",
             f"{row['loop_step_us']:.1f}", fig[f"loop_ratio[{arm}{tag}]"].text(),
             f"{row['batch_step_us']:.1f}", fig[f"batch_ratio[{arm}{tag}]"].text(),
             f"{row['logged_step_us']:.1f}", fig[f"logged_ratio[{arm}{tag}]"].text()]
            for part, tag in (("arms", ""), ("poses", "_pose"))
            for arm, row in res.get(part, {}).items()]
    return markdown_table(["arm", "bare mj_step µs", "closed loop µs", "loop ratio",
                           f"batch arm-step µs ({ARM_BATCH})", "batch ratio", "logged µs",
                           "logged ratio"], rows)


def main() -> None:
    """``python -m afsmc.bench.arms [--quick]``: the arms' part of ``afsmc bench`` alone."""
    import sys

    quick = "--quick" in sys.argv
    arms, figures = arm_figures(quick=quick, say=lambda msg: print(msg, file=sys.stderr))
    poses, pose_figures = arm_figures(quick=quick, scenarios=POSE_SCENARIO, label="_pose",
                                      say=lambda msg: print(msg, file=sys.stderr))
    res = {"arms": arms, "poses": poses, "quick": quick,
           "figures": {k: f.as_dict() for k, f in {**figures, **pose_figures}.items()}}
    print(arm_table(res))
    for name, verdict in arm_checks(res).items():
        print(f"{verdict:<12}  {name}")


if __name__ == "__main__":
    main()
