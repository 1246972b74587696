"""Validate a log against the analytic model, using nothing but the log (``afsmc validate``).

1. static: the attached MuJoCo model vs the analytic model (M, bias forces, tool-point
   Jacobian and position) at the logged states, with the payload each state was logged under;
   plus the logged tip sensor against the analytic x(q);
2. replay: from each logged state, one control period of the analytic model (RK4, the same
   substeps) under the logged tau + tau_ext must land on the next logged state;
3. trajectory: the attached scenario rerun on the analytic plant; the largest joint and tip
   deviation from the logged run.

Tolerances (``TOLERANCES``) are documented with the numbers measured on the paper scenarios in
README.md. A doctored log (torques scaled by 1 %, states nudged, the model's masses edited) fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import apply_payload
from afsmc.arm.params import ArmParams, Payload
from afsmc.check.model_check import compare_model
from afsmc.errors import UserError
from afsmc.log import LogData, read
from afsmc.sim.plant import AnalyticPlant, rk4_step
from afsmc.sim.result import RunResult
from afsmc.tables import text_table

__all__ = ["TOLERANCES", "Check", "ValidationReport", "validate_data", "validate_log"]

#: Largest residual accepted by each check (SI units; "model" is relative).
TOLERANCES = {
    "model": 1e-8,  # relative, as check-model (measured: 2.6e-10 to 3.9e-10)
    "tip_sensor": 1e-12,  # m (measured: <= 7e-16)
    "replay_q": 1e-12,  # rad per control step (measured: <= 7e-15)
    "replay_qd": 1e-9,  # rad/s per control step (measured: <= 3e-11)
    "trajectory_q": 1e-8,  # rad over the run (measured: <= 8e-12)
    "trajectory_tip": 1e-8,  # m over the run (measured: <= 1.1e-11)

}


@dataclass(frozen=True)
class Check:
    name: str
    value: float
    p99: float | None
    tolerance: float
    detail: str = ""

    @property
    def ok(self) -> bool:
        return bool(np.isfinite(self.value)) and self.value <= self.tolerance


@dataclass
class ValidationReport:
    log: str
    checks: list[Check]
    notes: list[str]

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def value(self, name: str) -> float:
        return next(c.value for c in self.checks if c.name == name)

    def table(self) -> str:
        rows = [[c.name, c.value, "-" if c.p99 is None else c.p99, c.tolerance,
                 "ok" if c.ok else "FAIL", c.detail] for c in self.checks]
        text = text_table(["check", "max", "p99", "tolerance", "", "what"], rows)
        return "\n".join([f"{self.log}:", text, *self.notes,
                          f"verdict: {'ok' if self.ok else 'FAIL'}"])


def _segments(result: RunResult, events: list, payload0: Payload | None):
    """Per logged row, the payload the plant held over [t_k, t_k+1] (events apply at t_k)."""
    held = [payload0] * result.steps
    current = payload0
    changes = sorted(events, key=lambda ev: ev.t)
    i = 0
    for k, t in enumerate(result.t):
        while i < len(changes) and changes[i].t <= t + 1e-12:
            current = changes[i].payload
            i += 1
        held[k] = current
    return held


def validate_log(path: Path | str, *, trajectory: bool = True) -> ValidationReport:
    return validate_data(read(path), name=str(path), trajectory=trajectory)


def validate_data(data: LogData, *, name: str = "log", trajectory: bool = True
                  ) -> ValidationReport:
    """Run the three checks on a log read by ``mcaplog.read``."""
    import yaml

    from afsmc.scenario.build import payload_events, payload_of, run, true_params
    from afsmc.scenario.files import scenario_from_dict

    if not data.scenario_yaml:
        raise UserError(f"{name}: the log has no scenario.yaml attachment")
    try:
        scn = scenario_from_dict(yaml.safe_load(data.scenario_yaml), source=f"{name}:scenario.yaml")
    except yaml.YAMLError:
        raise UserError(f"{name}: the attached scenario.yaml is not valid YAML") from None
    arm = true_params(scn)
    r = data.result
    if r.steps < 2:
        raise UserError(f"{name}: the log holds fewer than two steps")
    held = _segments(r, list(payload_events(scn)), payload_of(scn.plant.payload))
    checks: list[Check] = []
    notes: list[str] = []

    checks += _static(data, arm, r, held, name)
    every = int(r.info.get("every", 1))  # type: ignore[call-overload]
    if every == 1:
        checks += _replay(r, arm, held, scn.dt, scn.plant.substeps)
    else:
        notes.append(f"replay skipped: the log keeps every {every}th step only")
    if trajectory:
        rerun = run(scn, backend="analytic")
        n = min(rerun.steps, r.steps)
        if rerun.steps != r.steps:
            notes.append(f"the analytic rerun has {rerun.steps} steps, the log {r.steps}")
        dq = np.abs(rerun.q[:n] - r.q[:n]).max()
        dx = np.abs(rerun.x[:n] - r.x[:n]).max()
        checks.append(Check("trajectory_q", float(dq), None, TOLERANCES["trajectory_q"],
                            "rerun on the analytic plant: max |q_an - q_log| (rad)"))
        checks.append(Check("trajectory_tip", float(dx), None, TOLERANCES["trajectory_tip"],
                            "rerun on the analytic plant: max |x_an - x_log| (m)"))
    return ValidationReport(name, checks, notes)


def _static(data: LogData, arm: ArmParams, r: RunResult, held, name: str) -> list[Check]:
    if not data.model_xml:
        raise UserError(f"{name}: the log has no model.xml attachment")
    try:
        model = mujoco.MjModel.from_xml_string(data.model_xml)
    except ValueError as exc:
        raise UserError(f"{name}: the attached model.xml does not compile "
                        f"({str(exc).splitlines()[0]})") from None
    mjdata = mujoco.MjData(model)
    worst = 0.0
    pick = np.unique(np.linspace(0, r.steps - 1, min(r.steps, 400)).astype(int))
    by_payload: dict[object, list[int]] = {}
    for k in pick:
        by_payload.setdefault(held[k], []).append(int(k))
    for payload, rows in by_payload.items():
        apply_payload(model, mjdata, arm, payload)  # type: ignore[arg-type]
        dev = compare_model(model, arm, [(r.q[k], r.qd[k]) for k in rows],
                            payload=payload)  # type: ignore[arg-type]
        worst = max(worst, dev.worst)
    tip = max(np.abs(kin.tip_position(r.q[k], arm, held[k]) - r.x[k]).max() for k in range(
        0, r.steps, max(1, r.steps // 2000)))
    return [
        Check("model", worst, None, TOLERANCES["model"],
              f"attached model vs analytic M, bias, J at {len(pick)} logged states (relative)"),
        Check("tip_sensor", float(tip), None, TOLERANCES["tip_sensor"],
              "logged tip sensor vs analytic x(q) (m)"),
    ]


def _replay(r: RunResult, arm: ArmParams, held, dt: float, substeps: int) -> list[Check]:
    plant = AnalyticPlant(arm, timestep=dt / substeps)
    h = dt / substeps
    res_q = np.zeros(r.steps - 1)
    res_qd = np.zeros(r.steps - 1)
    for k in range(r.steps - 1):
        plant.payload = held[k]
        q, qd = r.q[k], r.qd[k]
        u = r.tau[k] + r.tau_ext[k]
        for _ in range(substeps):
            q, qd = rk4_step(plant.acceleration, q, qd, u, h)
        res_q[k] = np.abs(q - r.q[k + 1]).max()
        res_qd[k] = np.abs(qd - r.qd[k + 1]).max()
    return [
        Check("replay_q", float(res_q.max()), float(np.percentile(res_q, 99)),
              TOLERANCES["replay_q"], "one analytic step from each logged state (rad)"),
        Check("replay_qd", float(res_qd.max()), float(np.percentile(res_qd, 99)),
              TOLERANCES["replay_qd"], "one analytic step from each logged state (rad/s)"),
    ]
