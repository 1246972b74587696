"""Seeded fuzz of ``afsmc validate``: random scenarios, each run, logged, read back and validated.

Each case is a shipped paper or baseline scenario (so one of the nine laws) with random
overrides of the control period, the physics substeps, ``log.every``, the plant effects
(damping, armature, rods, control delay, torque limits, friction loss), a payload held or
grasped and released, the trajectory type, the feedback, sensor noise and quantization. What
must hold for every run that ends ok:

- its log validates ok, or "incomplete" where friction loss makes every dynamic check not
  applicable (never FAIL);
- the same log with its torques scaled by 1 % does not validate ok: FAIL, or "incomplete" on a
  friction log (there nothing integrates the motion, so nothing can see it).

``python -m afsmc.check.fuzz --runs N --seed S`` runs N cases and prints each broken one as the
``afsmc run`` command that makes it; the test suite runs a few (``tests/test_fuzz.py``).
"""

from __future__ import annotations

import argparse
import copy
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from afsmc.check.validate import validate_data
from afsmc.errors import UserError
from afsmc.log import read, write

__all__ = ["BASES", "Case", "Outcome", "draw", "fuzz", "main", "run_case"]

BASES = ("paper/step1_smc.yaml", "paper/step2_fsmc.yaml", "paper/step3_1_afsmc61.yaml",
         "paper/step3_2_afsmc80.yaml", "paper/step3_3_shahnazi.yaml", "baselines/smc19.yaml",
         "baselines/smc_boundary.yaml", "baselines/computed_torque.yaml",
         "baselines/super_twisting.yaml")
TAMPER = 1.01  # the torques of the tampered log, times the logged ones


@dataclass(frozen=True)
class Case:
    """A shipped scenario and its dotted-key overrides (YAML values)."""

    base: str
    overrides: tuple[tuple[str, Any], ...]

    def command(self) -> str:
        """The ``afsmc run`` command line that runs this case."""
        import json

        sets = " ".join(f"--set '{k}={json.dumps(v, separators=(',', ':'))}'"
                        for k, v in self.overrides)
        return f"afsmc run {self.base} {sets}"


@dataclass
class Outcome:
    """``status``: the run's; ``verdict``, ``tampered``: the verdicts of its log and of the log
    with torques x 1.01 ("" when the run did not end ok or the scenario was refused)."""

    case: Case
    status: str
    verdict: str = ""
    tampered: str = ""
    friction: bool = False
    failed: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def broken(self) -> bool:
        """A right log that does not validate, or a tampered one that does."""
        if self.status != "ok":
            return False
        right = {"incomplete"} if self.friction else {"ok"}
        wrong = {"FAIL", "incomplete"} if self.friction else {"FAIL"}
        return self.verdict not in right or self.tampered not in wrong


def _pair(rng: np.random.Generator, lo: float, hi: float) -> list[float]:
    return [round(float(v), 4) for v in rng.uniform(lo, hi, 2)]


def draw(rng: np.random.Generator, *, max_duration: float = 1.0) -> Case:
    """One random case; ``max_duration``: the longest run (s)."""
    duration = round(float(rng.uniform(0.3, max(max_duration, 0.3))), 3)
    dt = float(rng.choice([0.0005, 0.001, 0.002]))
    o: dict[str, Any] = {"duration": duration, "dt": dt,
                         "plant.substeps": int(rng.choice([1, 1, 2])),
                         "log.every": int(rng.choice([1, 1, 2, 5, 10])),
                         "seed": int(rng.integers(0, 1000))}
    if rng.random() < 0.3:
        o["plant.links"] = "rod"
    if rng.random() < 0.25:
        o["plant.joint_damping"] = _pair(rng, 0.0, 1.0)
    if rng.random() < 0.25:
        o["plant.armature"] = _pair(rng, 0.0, 0.05)
    if rng.random() < 0.15:
        o["plant.control_delay"] = int(rng.integers(1, 3))
    if rng.random() < 0.2:
        o["plant.torque_limit"] = [round(float(rng.uniform(150.0, 400.0)), 1)] * 2
    if rng.random() < 0.2:
        o["plant.joint_friction"] = _pair(rng, 0.3, 3.0)
    payload = {"mass": round(float(rng.uniform(0.2, 2.0)), 3),
               "offset": [round(float(rng.uniform(0.0, 0.15)), 3),
                          round(float(rng.uniform(-0.05, 0.05)), 3)]}
    chance = rng.random()
    if chance < 0.1:
        o["plant.payload"] = payload
    elif chance < 0.4:
        t1 = round(float(rng.uniform(0.1, 0.5)) * duration, 3)
        events: list[dict[str, Any]] = [{"t": t1, "grasp": payload,
                                         "update_nominal": bool(rng.random() < 0.5)}]
        if rng.random() < 0.5:
            events.append({"t": round(t1 + 0.4 * (duration - t1), 3), "release": True})
        o["plant.events"] = events
    kind = rng.choice(["circle", "circle", "figure_eight", "minimum_jerk", "hold"])
    if kind == "figure_eight":
        o["trajectory"] = {"type": "figure_eight", "period": round(float(rng.uniform(4, 10)), 2)}
    elif kind == "minimum_jerk":  # a move that ends at rest, then a hold
        o["trajectory"] = {"type": "minimum_jerk", "start": [1.0, 0.5],
                           "goal": [round(1.0 + float(v), 3) for v in rng.uniform(-0.2, 0.2, 2)],
                           "move_time": round(float(rng.uniform(0.2, 0.8)) * duration, 3)}
    elif kind == "hold":
        o["trajectory"] = {"type": "hold",
                           "point": [round(1.0 + float(v), 3) for v in rng.uniform(-0.2, 0.2, 2)]}
    if rng.random() < 0.15:
        o["controller.feedback"] = "nominal_fk"
    if rng.random() < 0.3:
        o["noise.tip_position"] = round(float(rng.uniform(0.0, 1e-5)), 9)
        o["noise.joint_velocity"] = round(float(rng.uniform(0.0, 1e-4)), 9)
    if rng.random() < 0.15:
        o["noise.quantization.joint_position"] = 1e-4
        o["noise.quantization.tip_position"] = float(rng.choice([0.0, 1e-4]))
    return Case(str(rng.choice(BASES)), tuple(o.items()))


def run_case(case: Case, folder: Path) -> Outcome:
    """Run, log, read back and validate one case, then its log with the torques x 1.01."""
    from afsmc.scenario.build import run
    from afsmc.scenario.files import apply_overrides, read_yaml, scenario_from_dict, to_yaml
    from afsmc.scenario.shipped import scenario_path

    try:
        raw = apply_overrides(read_yaml(scenario_path(case.base)), list(case.overrides))
        scn = scenario_from_dict(raw, source=case.base)
        result = run(scn)
    except UserError as exc:  # e.g. a path that leaves the workspace: not a run
        return Outcome(case, "refused", notes=[str(exc)])
    friction = bool(np.any(np.asarray(scn.plant.joint_friction) > 0))
    out = Outcome(case, result.status, friction=friction)
    if result.status != "ok":
        return out
    path = write(folder / "fuzz.mcap", result, scenario_yaml=to_yaml(scn),
                 model_xml=result.info.get("model_xml"),  # type: ignore[arg-type]
                 metrics={}, every=scn.log.every, viewer_rate=scn.log.viewer_rate)
    data = read(path)
    report = validate_data(data, name=case.base)
    out.verdict, out.failed, out.notes = report.verdict, [c.name for c in report.failed], \
        report.notes
    doctored = copy.deepcopy(data)
    doctored.result.series["tau"] *= TAMPER
    out.tampered = validate_data(doctored, name="tampered").verdict
    return out


def fuzz(runs: int, *, seed: int = 0, max_duration: float = 1.0,
         progress: Callable[[int, Outcome], None] | None = None) -> list[Outcome]:
    """``runs`` seeded cases (the same seed draws the same cases), each run and validated."""
    rng = np.random.default_rng(seed)
    outcomes = []
    with tempfile.TemporaryDirectory(prefix="afsmc-fuzz-") as tmp:
        for i in range(runs):
            outcome = run_case(draw(rng, max_duration=max_duration), Path(tmp))
            outcomes.append(outcome)
            if progress is not None:
                progress(i, outcome)
    return outcomes


def main(argv: list[str] | None = None) -> int:
    """``python -m afsmc.check.fuzz``: exit 0 when no case is broken, 1 otherwise, 2 on bad
    input."""
    p = argparse.ArgumentParser(prog="python -m afsmc.check.fuzz", description=__doc__.split(
        "\n")[0])
    p.add_argument("--runs", type=int, default=200, help="cases to draw (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the draw (default 0)")
    p.add_argument("--max-duration", type=float, default=1.0,
                   help="longest run in s (default 1; 0.3 s or more)")
    args = p.parse_args(argv)
    if args.runs < 1:
        print("--runs: must be at least 1", file=sys.stderr)
        return 2
    if not args.max_duration >= 0.3:
        print("--max-duration: must be at least 0.3 s", file=sys.stderr)
        return 2

    def show(i: int, o: Outcome) -> None:
        mark = "BROKEN" if o.broken else "ok"
        print(f"{i + 1:4d} {mark:6s} run {o.status:8s} log {o.verdict or '-':10s} "
              f"x1.01 {o.tampered or '-':10s} {o.case.base}", flush=True)

    outcomes = fuzz(args.runs, seed=args.seed, max_duration=args.max_duration, progress=show)
    broken = [o for o in outcomes if o.broken]
    ended_ok = sum(o.status == "ok" for o in outcomes)
    parted = sum(any("parts from the log" in n for n in o.notes) for o in outcomes)
    print(f"{len(outcomes)} cases: {ended_ok} ended ok ({parted} with a rerun from t = 0 that "
          f"parted), {sum(o.status == 'refused' for o in outcomes)} refused, "
          f"{len(broken)} broken")
    for o in broken:
        print(f"BROKEN: log {o.verdict} (failed: {', '.join(o.failed) or '-'}), tampered "
              f"{o.tampered}: {o.case.command()}")
    for o in outcomes:
        if not o.broken and any("parts from the log" in n for n in o.notes):
            print(f"parted, {o.verdict}: {o.case.command()}")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
