"""Validate a log against the analytic model, using nothing but the log (``afsmc validate``).

Checks, by kind (``afsmc.check.checks``):

- model: the attached MuJoCo model against the analytic model at the logged states, with the
  payload each state was logged under: M, bias forces, tool-point Jacobian and position
  (``model``), and the full forward dynamics, MuJoCo's qacc against M^-1 (tau + tau_ext - h)
  under the logged and random torques (``forward_dynamics``: any force outside eq. (1), such
  as damping, friction loss, springs or gravity compensation, fails it);
- log: the logged tip sensor against x(q), the logged tau_ext against J_true(q)^T F_ext
  (``afsmc.check.log_kinematics``);
- dynamic: the per-step replay (``afsmc.check.replay``; not applicable to a thinned log) and
  the attached scenario rerun on the analytic plant, compared at the logged times
  (``afsmc.check.rerun``; ``trajectory=False`` skips it).

The analytic side of every check is one ``AnalyticModel`` (``afsmc.check.analytic``), the
rerun's own plant. The verdict is ok only when every check that ran passed and at least one
dynamic check ran; "incomplete" when none did. Tolerances: ``afsmc.check.tolerances``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from afsmc.arm.mjcf import apply_payload
from afsmc.arm.params import Payload
from afsmc.check.analytic import AnalyticModel
from afsmc.check.checks import Check, ValidationReport
from afsmc.check.log_kinematics import log_kinematics_checks
from afsmc.check.model_check import compare_model
from afsmc.check.replay import replay_checks
from afsmc.check.rerun import rerun_checks, rerun_skipped
from afsmc.check.tolerances import TOLERANCES
from afsmc.errors import UserError
from afsmc.log import LogData, read
from afsmc.sim.result import RunResult

__all__ = ["TOLERANCES", "Check", "ValidationReport", "validate_data", "validate_log"]

MODEL_STATES = 400  # logged states at which the attached model is compared (evenly spread)


def held_payloads(t: np.ndarray, events: Sequence, payload0: Payload | None
                  ) -> list[Payload | None]:
    """Per logged time t[k] (s), the payload the plant held over [t_k, t_k+1] (events apply
    at the first control step at or after their time)."""
    held: list[Payload | None] = []
    current = payload0
    changes = sorted(events, key=lambda ev: ev.t)
    i = 0
    for tk in t:
        while i < len(changes) and changes[i].t <= tk + 1e-12:
            current = changes[i].payload
            i += 1
        held.append(current)
    return held


def validate_log(path: Path | str, *, trajectory: bool = True) -> ValidationReport:
    return validate_data(read(path), name=str(path), trajectory=trajectory)


def validate_data(data: LogData, *, name: str = "log", trajectory: bool = True
                  ) -> ValidationReport:
    """Every check on a log read by ``afsmc.log.read``; ``trajectory=False``: no rerun."""
    import yaml

    from afsmc.scenario.build import payload_events, payload_of, run
    from afsmc.scenario.files import scenario_from_dict

    if not data.scenario_yaml:
        raise UserError(f"{name}: the log has no scenario.yaml attachment")
    try:
        scn = scenario_from_dict(yaml.safe_load(data.scenario_yaml), source=f"{name}:scenario.yaml")
    except yaml.YAMLError:
        raise UserError(f"{name}: the attached scenario.yaml is not valid YAML") from None
    r = data.result
    if r.steps < 2:
        raise UserError(f"{name}: the log holds fewer than two steps")
    every = int(r.info.get("every", 1))  # type: ignore[call-overload]
    try:
        analytic = AnalyticModel.of_scenario(scn)
    except UserError as exc:
        raise UserError(f"{name}:scenario.yaml: {exc}") from None
    held = held_payloads(r.t, payload_events(scn), payload_of(scn.plant.payload))
    checks = _model_checks(data, analytic, r, held, name)
    checks += log_kinematics_checks(r, analytic, held)
    checks += replay_checks(r, analytic, held, substeps=scn.plant.substeps, every=every)
    notes: list[str] = []
    if trajectory:
        rerun, rerun_notes = rerun_checks(r, run(scn, backend="analytic"), every=every)
        checks += rerun
        notes += rerun_notes
    else:
        checks += rerun_skipped("--no-rerun")
    return ValidationReport(name, checks, notes)


def _model_checks(data: LogData, analytic: AnalyticModel, r: RunResult,
                  held: Sequence[Payload | None], name: str) -> list[Check]:
    """``model`` and ``forward_dynamics`` at up to MODEL_STATES logged states."""
    if not data.model_xml:
        raise UserError(f"{name}: the log has no model.xml attachment")
    try:
        model = mujoco.MjModel.from_xml_string(data.model_xml)
    except ValueError as exc:
        raise UserError(f"{name}: the attached model.xml does not compile "
                        f"({str(exc).splitlines()[0]})") from None
    mjdata = mujoco.MjData(model)
    terms = forward = 0.0
    pick = np.unique(np.linspace(0, r.steps - 1, min(r.steps, MODEL_STATES)).astype(int))
    by_payload: dict[Payload | None, list[int]] = {}
    for k in pick:
        by_payload.setdefault(held[k], []).append(int(k))
    for payload, rows in by_payload.items():
        apply_payload(model, mjdata, analytic.params, payload)

        def acceleration(q, qd, u, payload=payload):
            return analytic.acceleration(q, qd, u, payload=payload)

        dev = compare_model(model, analytic.params, [(r.q[k], r.qd[k]) for k in rows],
                            payload=payload, acceleration=acceleration,
                            torques=[(r.tau[k], r.tau_ext[k]) for k in rows])
        terms, forward = max(terms, dev.terms), max(forward, dev.forward_dynamics)
    return [
        Check("model", "model", terms, None, TOLERANCES["model"],
              f"MuJoCo's M, bias, J, tip vs analytic at {len(pick)} logged states (rel.)"),
        Check("forward_dynamics", "model", forward, None, TOLERANCES["forward_dynamics"],
              "MuJoCo's qacc vs analytic M^-1 (tau + tau_ext - h), logged and random "
              "torques (rel.)"),
    ]
