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
  (``afsmc.check.rerun``; ``trajectory=False`` skips it). Where that rerun parts from the log
  after the first row, at a rounding tie of a quantized measurement (``afsmc.check.rounding``)
  it is compared before the tie; otherwise the same closed loop restarted at every logged state
  (``afsmc.check.resync``) judges every row, as a chattering loop that amplifies the last bit
  needs.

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
from afsmc.check.rerun import (
    first_failing_row,
    rerun_checks,
    rerun_not_applicable,
    rerun_residuals,
    rerun_skipped,
)
from afsmc.check.resync import parted_rerun_checks
from afsmc.check.rounding import first_rounding_tie
from afsmc.check.tolerances import TOLERANCES
from afsmc.control.registry import Imports
from afsmc.errors import UserError
from afsmc.log import LogData, read
from afsmc.sim.events import payload_per_row
from afsmc.sim.result import RunResult

__all__ = ["TOLERANCES", "Check", "ValidationReport", "validate_data", "validate_log"]

MODEL_STATES = 400  # logged states at which the attached model is compared (evenly spread)


def validate_log(path: Path | str, *, trajectory: bool = True,
                 imports: Imports = ()) -> ValidationReport:
    return validate_data(read(path), name=str(path), trajectory=trajectory, imports=imports)


def validate_data(data: LogData, *, name: str = "log", trajectory: bool = True,
                  imports: Imports = ()) -> ValidationReport:
    """Every check on a log read by ``afsmc.log.read``; ``trajectory=False``: no rerun.

    The log's attached scenario is content the user did not write: a ``controller.type``
    import path in it is imported only if its module is in ``imports`` (the modules the user
    named, ``--allow-import``); otherwise ``UserError`` before anything is imported."""
    import yaml

    from afsmc.scenario.files import scenario_from_dict
    from afsmc.scenario.sources import PAPER_ARM, payload_of, source_of
    from afsmc.scenario.yaml_io import load_yaml

    if not data.scenario_yaml:
        raise UserError(f"{name}: the log has no scenario.yaml attachment")
    try:
        scn = scenario_from_dict(load_yaml(data.scenario_yaml), source=f"{name}:scenario.yaml",
                                 imports=imports)
    except yaml.YAMLError:
        raise UserError(f"{name}: the attached scenario.yaml is not valid YAML") from None
    r = data.result
    if r.steps < 2:
        raise UserError(f"{name}: the log holds fewer than two steps")
    if source_of(scn) is not PAPER_ARM:  # no closed forms: checked against Pinocchio alone
        from afsmc.check.pinocchio_checks import validate_arm_log

        return validate_arm_log(data, scn, name=name, trajectory=trajectory)
    every = int(r.info.get("every", 1))  # type: ignore[call-overload]
    try:
        analytic = AnalyticModel.of_scenario(scn)
    except UserError as exc:
        raise UserError(f"{name}:scenario.yaml: {exc}") from None
    held = payload_per_row(r.t, payload_of(scn.plant.payload), _events(scn))
    checks = _model_checks(data, analytic, r, held, name)
    checks.append(_pinocchio_check(data, analytic, r, held))
    checks += log_kinematics_checks(r, analytic, held)
    checks += replay_checks(r, analytic, held, substeps=scn.plant.substeps, every=every)
    notes: list[str] = []
    if analytic.not_modelled:
        checks += rerun_not_applicable(analytic.not_modelled)
    elif trajectory:
        rerun, rerun_notes = _rerun_checks(scn, r, every)
        checks += rerun
        notes += rerun_notes
    else:
        checks += rerun_skipped("--no-rerun")
    return ValidationReport(name, checks, notes)


def _rerun_checks(scn, r: RunResult, every: int) -> tuple[list[Check], list[str]]:
    """The rerun checks; where a quantized measurement of the rerun lay within a rounding tie of
    the log's before they part (``afsmc.check.rounding``), only the rows before it; where they
    part without one, with the rerun restarted at every logged state (``_parted``)."""
    from afsmc.scenario.build import build, run

    rerun = run(scn, backend="analytic")
    checks, notes = rerun_checks(r, rerun, every=every)
    quanta = {"joint_position": scn.noise.quantization.joint_position,
              "tip_position": scn.noise.quantization.tip_position
              if scn.controller.feedback == "sensor" else 0.0}
    failed = first_failing_row(r, rerun, every=every)
    if failed is None or not checks[0].ok:
        return checks, notes
    if not any(v > 0 for v in quanta.values()):
        return _parted(scn, r, rerun, every, failed, checks, notes)
    noise = build(scn.model_copy(update={"plant": scn.plant.model_copy(
        update={"backend": "analytic"})})).sensor_noise
    n = rerun.steps
    noise = np.zeros((n, 4, 2)) if noise is None else noise[:n]
    rows, res = rerun_residuals(r, rerun, every=every)
    agreed = rows < failed
    agreement = {"joint_position": float(res["q"][agreed].max(initial=0.0)),
                 "tip_position": float(res["x"][agreed].max(initial=0.0))}
    measured = {"joint_position": rerun.q + noise[:, 2], "tip_position": rerun.x + noise[:, 0]}
    tie = first_rounding_tie(measured, quanta, agreement, before=failed * every + 1)
    if tie is None:
        return _parted(scn, r, rerun, every, failed, checks, notes)
    if tie.step == 0:
        why = tie.describe(0.0) + "; nothing before it"
        return rerun_not_applicable(why), notes
    checks, notes = rerun_checks(r, rerun, every=every, before_step=tie.step)
    return checks, [*notes, tie.describe(float(rerun.t[tie.step]))]


def _parted(scn, r: RunResult, rerun: RunResult, every: int, failed: int, checks: list[Check],
            notes: list[str]) -> tuple[list[Check], list[str]]:
    """A rerun that parts from the log at logged row ``failed``: at row 0 the log does not start
    as the scenario does (the checks as they are); later, it may be a closed loop amplifying
    the last bit, which the rerun restarted at every logged state tells (``afsmc.check.resync``)."""
    if failed == 0:
        return checks, notes
    return parted_rerun_checks(scn, r, rerun, every=every, parted=failed)


def _pinocchio_check(data: LogData, analytic: AnalyticModel, r: RunResult,
                     held: Sequence[Payload | None]) -> Check:
    """The independent check of any arm, on the paper's arm too (``pinocchio_checks``)."""
    from afsmc.check.pinocchio_checks import paper_arm_pinocchio

    rows = np.unique(np.linspace(0, r.steps - 1, min(r.steps, MODEL_STATES)).astype(int))
    return paper_arm_pinocchio(str(data.model_xml), analytic.params, r, held, rows)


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
        dev = compare_model(model, analytic.params, [(r.q[k], r.qd[k]) for k in rows],
                            payload=payload, analytic=analytic,
                            torques=[(r.tau[k], r.tau_ext[k]) for k in rows])
        terms, forward = max(terms, dev.terms), max(forward, dev.forward_dynamics)
    friction = analytic.friction_bound
    forward_what = ("MuJoCo's qacc vs analytic M^-1 (tau + tau_ext - h - D qd), logged and random "
                    "torques (rel.)")
    if friction.any():
        forward_what += (f"; friction force taken from MuJoCo, bounded by the declared "
                         f"[{friction[0]:g}, {friction[1]:g}] N m (a smaller friction passes)")
    return [
        Check("model", "model", terms, None, TOLERANCES["model"],
              f"MuJoCo's M, bias, J, tip vs analytic at {len(pick)} logged states (rel.)"),
        Check("forward_dynamics", "model", forward, None, TOLERANCES["forward_dynamics"],
              forward_what),
    ]


def _events(scn) -> tuple:
    """The paper arm's payload events as the run had them."""
    from afsmc.scenario.sources import payload_of
    from afsmc.sim.outcome import PayloadEvent

    return tuple(PayloadEvent(ev.t, payload_of(ev.grasp), ev.update_nominal)
                 for ev in scn.plant.events)
