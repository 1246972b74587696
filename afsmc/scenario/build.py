"""From a validated scenario to plain objects, and the one call that runs it.

``build`` turns a ``Scenario`` (afsmc.schema) into a ``Setup`` of plain values: a plant, a
controller, a trajectory, the disturbance and noise arrays, the payload events. ``run`` is
``build`` then ``runner.simulate``. Nothing below this layer sees the scenario object.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.params import ArmParams, InvalidParameter, Payload, PlantEffects
from afsmc.control import TaskSpaceController
from afsmc.control.registry import resolve_law
from afsmc.errors import UserError
from afsmc.scenario.schema import Scenario
from afsmc.sim.disturbances import (
    Constant,
    Disturbance,
    SensorNoise,
    Sine,
    Step,
    WhiteNoise,
    total_disturbance,
)
from afsmc.sim.plant import make_plant
from afsmc.sim.result import RunResult
from afsmc.sim.runner import PayloadEvent, simulate
from afsmc.sim.trajectories import (
    Circle,
    FigureEight,
    Hold,
    MinimumJerk,
    PathError,
    Trajectory,
    check_path,
)

__all__ = [
    "Setup",
    "build",
    "make_controller",
    "make_trajectory",
    "nominal_params",
    "payload_of",
    "plant_effects",
    "run",
    "true_params",
]


@dataclass
class Setup:
    """Everything ``runner.simulate`` needs, as plain values."""

    plant: Any
    controller: TaskSpaceController
    trajectory: Trajectory
    duration: float
    dt: float
    q0: np.ndarray
    qd0: np.ndarray
    T_dX: np.ndarray
    sensor_noise: np.ndarray | None
    substeps: int
    torque_limit: np.ndarray | None
    feedback: str
    events: tuple[PayloadEvent, ...]
    max_error: float
    name: str
    info: dict[str, Any] = field(default_factory=dict)
    control_delay: int = 0
    quantization: tuple[float, float] = (0.0, 0.0)

    def simulate_kwargs(self) -> dict[str, Any]:
        return {
            k: getattr(self, k)
            for k in (
                "plant",
                "controller",
                "trajectory",
                "duration",
                "dt",
                "q0",
                "qd0",
                "T_dX",
                "sensor_noise",
                "substeps",
                "torque_limit",
                "feedback",
                "events",
                "max_error",
                "name",
                "control_delay",
                "quantization",
            )
        }


def true_params(scn: Scenario) -> ArmParams:
    p = scn.plant
    return ArmParams(L1=p.L1, L2=p.L2, m1=p.m1, m2=p.m2, g=p.g)


def plant_effects(scn: Scenario) -> PlantEffects | None:
    """The true arm's effects beyond eq. (1), or None when it has none (the paper's arm)."""
    p = scn.plant
    effects = PlantEffects(joint_damping=_pair(p.joint_damping),
                           joint_friction=_pair(p.joint_friction),
                           armature=_pair(p.armature), links=p.links)
    return None if effects == PlantEffects() else effects


def nominal_params(scn: Scenario) -> ArmParams:
    p = scn.nominal
    return ArmParams(L1=p.L1, L2=p.L2, m1=p.m1, m2=p.m2, g=p.g)


def payload_of(spec) -> Payload | None:
    return None if spec is None else Payload(spec.mass, tuple(spec.offset))


def payload_events(scn: Scenario) -> tuple[PayloadEvent, ...]:
    return tuple(
        PayloadEvent(ev.t, None if ev.release else payload_of(ev.grasp), ev.update_nominal)
        for ev in scn.plant.events
    )


def make_controller(scn: Scenario) -> TaskSpaceController:
    """The law that ``controller.type`` names, built from its validated ``Spec`` with the
    nominal model of the scenario."""
    law = resolve_law(scn.controller.type)
    try:
        return law.from_spec(scn.controller, nominal=nominal_params(scn), dt=scn.dt,
                             nominal_payload=payload_of(scn.nominal.payload))
    except ValueError as exc:
        raise UserError(f"controller.{exc}") from None


def _pair(values) -> tuple[float, float]:
    """A validated two-item list of the schema as the (x, y) tuple the math layer takes."""
    a, b = values
    return float(a), float(b)


def make_trajectory(scn: Scenario) -> Trajectory:
    t = scn.trajectory
    if t.type == "circle":
        return Circle(_pair(t.centre), t.radius, t.period, t.phase)
    if t.type == "figure_eight":
        return FigureEight(_pair(t.centre), _pair(t.amplitude), t.period)
    if t.type == "minimum_jerk":
        return MinimumJerk(_pair(t.start), _pair(t.goal), t.move_time, t.t0)
    return Hold(_pair(t.point))


def make_disturbances(scn: Scenario) -> list[Disturbance]:
    out: list[Disturbance] = []
    for d in scn.disturbance:
        if d.type == "sine":
            out.append(Sine(_pair(d.amplitude), d.omega, d.phase))
        elif d.type == "step":
            out.append(Step(_pair(d.value), d.t0))
        elif d.type == "constant":
            out.append(Constant(_pair(d.value)))
        else:
            out.append(WhiteNoise(_pair(d.sigma)))
    return out


def initial_state(
    scn: Scenario, trajectory: Trajectory, arm: ArmParams, payload: Payload | None
) -> tuple[np.ndarray, np.ndarray]:
    ini = scn.initial
    if ini.q is not None:
        q0 = np.asarray(ini.q, dtype=float)
    else:
        x0, _, _ = trajectory.at(0.0)
        try:
            q0 = kin.inverse_kinematics(
                x0 + np.asarray(ini.tip_offset), arm, payload, elbow=ini.elbow
            )
        except kin.Unreachable as exc:
            raise UserError(f"initial.tip_offset: {exc}") from None
    return q0, np.asarray(ini.qd, dtype=float)


def preflight(scn: Scenario) -> tuple[Trajectory, TaskSpaceController, np.ndarray, np.ndarray]:
    """The checks that need physics, before anything runs: the path is reachable and clear of
    the singularity for every payload held, the gains make a controller, the start is
    reachable. Raises ``UserError`` naming the field."""
    try:
        arm = true_params(scn)
    except InvalidParameter as exc:
        raise UserError(f"plant.{exc}") from None
    payload0 = payload_of(scn.plant.payload)
    trajectory = make_trajectory(scn)
    held = (payload0, *(ev.payload for ev in payload_events(scn)))
    try:
        check_path(trajectory, arm, duration=scn.duration,
                   min_sin_q2=scn.trajectory.singularity_margin, payloads=held)
    except PathError as exc:
        raise UserError(f"trajectory: {exc}") from None
    controller = make_controller(scn)
    q0, qd0 = initial_state(scn, trajectory, arm, payload0)
    return trajectory, controller, q0, qd0


def load_checked(path, overrides=None) -> Scenario:
    """``scenario_file.load_scenario`` plus ``preflight``; errors name the file and the field."""
    from pathlib import Path

    from afsmc.scenario.files import load_scenario

    scn = load_scenario(path, overrides)
    try:
        preflight(scn)
    except UserError as exc:
        raise UserError(f"{Path(path).name}: {exc}") from None
    return scn


def build(scn: Scenario) -> Setup:
    """Plain objects for ``simulate``; refuses an unreachable or near-singular path."""
    trajectory, controller, q0, qd0 = preflight(scn)
    arm = true_params(scn)
    payload0 = payload_of(scn.plant.payload)
    events = payload_events(scn)
    effects = plant_effects(scn)
    if effects is not None and effects.has_friction and scn.plant.backend == "analytic":
        raise UserError("plant.joint_friction: the analytic backend cannot model friction loss "
                        "(a constraint force in MuJoCo); use backend mujoco")
    plant = make_plant(scn.plant.backend, arm, timestep=scn.dt / scn.plant.substeps,
                       payload=payload0, effects=effects)
    n = round(scn.duration / scn.dt) + 1
    ts = np.arange(n) * scn.dt
    rng = np.random.default_rng(scn.seed)
    T_dX = total_disturbance(make_disturbances(scn), ts, rng)
    noise = SensorNoise(**scn.noise.model_dump(exclude={"quantization"}))
    sensor_noise = noise.draw(n, rng) if noise.active else None
    limit = None if scn.plant.torque_limit is None else np.asarray(scn.plant.torque_limit)
    return Setup(
        plant=plant,
        controller=controller,
        trajectory=trajectory,
        duration=scn.duration,
        dt=scn.dt,
        q0=q0,
        qd0=qd0,
        T_dX=T_dX,
        sensor_noise=sensor_noise,
        substeps=scn.plant.substeps,
        torque_limit=limit,
        feedback=scn.controller.feedback,
        events=events,
        max_error=scn.max_error,
        name=scn.name,
        control_delay=scn.plant.control_delay,
        quantization=(scn.noise.quantization.joint_position,
                      scn.noise.quantization.tip_position),
        info={
            "seed": scn.seed,
            "backend": scn.plant.backend,
            "arm": arm.as_dict(),
            "payload0": None if payload0 is None
            else {"mass": payload0.mass, "offset": list(payload0.offset)},
        },
    )


def run(scn: Scenario, *, progress=None, backend: str | None = None) -> RunResult:
    """Build and simulate a scenario (optionally on another plant backend)."""
    if backend is not None and backend != scn.plant.backend:
        scn = scn.model_copy(update={"plant": scn.plant.model_copy(update={"backend": backend})})
    setup = build(scn)
    result = simulate(**setup.simulate_kwargs(), progress=progress)
    result.info.update(setup.info)
    result.info["adaptive_parameters"] = setup.controller.adaptive_parameters
    result.info["fuzzy_rules"] = setup.controller.fuzzy_rules
    if getattr(setup.plant, "model_xml", None):
        result.info["model_xml"] = setup.plant.model_xml
    return result
