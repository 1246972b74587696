"""A scenario of any arm as a ``Setup`` of plain values for ``simulate.simulate``, checked
before it runs, and the one call that runs it.

``build`` asks the arm's source (``afsmc.scenario.sources``) for the plant, the nominal model,
the start and the path check, and builds what every arm shares: the path, the law, the
disturbance and noise arrays, the payload events, the torque limits. It refuses, with one line
naming the field, an arm the harness cannot drive, vectors of the wrong dimension, gains that
cannot be built and a path the true arm cannot follow. ``run`` is ``build`` then ``simulate``.
Nothing below this layer sees the scenario object.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afsmc.arm import orientation as ori
from afsmc.control import TaskSpaceController
from afsmc.errors import UserError
from afsmc.scenario.schema import Scenario, law_of
from afsmc.scenario.sources import BuiltArm, source_of
from afsmc.sim.disturbances import Constant, Disturbance, Sine, Step, WhiteNoise, total_disturbance
from afsmc.sim.orientation_paths import (
    FixedOrientation,
    LookAt,
    OrientationPath,
    PosePath,
    Slerp,
    Turn,
)
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.paths import Circle3, FigureEight3, HoldPoint
from afsmc.sim.result import RunResult
from afsmc.sim.simulate import simulate
from afsmc.sim.trajectories import Circle, FigureEight, MinimumJerk, Trajectory

__all__ = ["ENGINES", "Setup", "annotate", "build", "make_controller", "make_disturbances",
           "make_trajectory", "pose_defaults", "run"]

ENGINES = ("auto", "compiled", "readable")
_SIMULATE_KEYS = ("plant", "controller", "trajectory", "duration", "dt", "q0", "qd0", "T_dX",
                  "sensor_noise", "substeps", "torque_limit", "feedback", "events", "max_error",
                  "name", "control_delay", "quantization")


@dataclass
class Setup:
    """Everything ``simulate.simulate`` needs, as plain values, and what the log records of
    the setup (``info``)."""

    plant: Any
    controller: TaskSpaceController
    trajectory: Trajectory
    duration: float
    dt: float
    q0: np.ndarray
    qd0: np.ndarray
    T_dX: np.ndarray
    sensor_noise: tuple[np.ndarray, ...] | None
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
        return {k: getattr(self, k) for k in _SIMULATE_KEYS}


def _vector(value: Any, m: int, where: str) -> tuple[float, ...]:
    if len(value) != m:
        raise UserError(f"{where}: give {m} numbers (the arm's task space has {m} axes)")
    return tuple(float(v) for v in value)


def make_trajectory(spec: Any, m: int, axis: tuple[float, float, float] | None = None
                    ) -> Trajectory:
    """The path of a validated ``trajectory`` section in an m-axis task space (m = 6: a pose,
    the position path in 3-D with ``orientation``; m = 5: with the pointed tool-frame
    ``axis``)."""
    if spec.orientation is not None:
        position = make_trajectory(spec.model_copy(update={"orientation": None}), 3)
        return PosePath(position, make_orientation(spec.orientation, position), axis)
    if spec.type == "circle":
        c = _vector(spec.centre, m, "trajectory.centre")
        if m == 2:
            return Circle(c, spec.radius, spec.period, spec.phase)  # type: ignore[arg-type]
        return Circle3(c, tuple(spec.normal), spec.radius, spec.period,  # type: ignore[arg-type]
                       spec.phase)
    if spec.type == "figure_eight":
        c = _vector(spec.centre, m, "trajectory.centre")
        amp = (float(spec.amplitude[0]), float(spec.amplitude[1]))
        if m == 2:
            return FigureEight(c, amp, spec.period)  # type: ignore[arg-type]
        return FigureEight3(c, tuple(spec.normal), amp, spec.period)  # type: ignore[arg-type]
    if spec.type == "minimum_jerk":
        return MinimumJerk(_vector(spec.start, m, "trajectory.start"),
                           _vector(spec.goal, m, "trajectory.goal"), spec.move_time, spec.t0)
    return HoldPoint(_vector(spec.point, m, "trajectory.point"))


def rotation_of(spec: Any) -> np.ndarray:
    """A validated ``Rotation`` as a matrix (3, 3)."""
    return ori.matrix_of_rpy(*spec.rpy) if spec.rpy is not None else ori.matrix_of_quat(
        np.asarray(spec.quaternion, dtype=float))


def make_orientation(spec: Any, position: Trajectory) -> OrientationPath:
    """The orientation path of a validated ``trajectory.orientation`` section."""
    if spec.type == "fixed":
        return FixedOrientation(rotation_of(spec.rotation))
    if spec.type == "slerp":
        return Slerp(rotation_of(spec.start), rotation_of(spec.goal), spec.move_time, spec.t0)
    if spec.type == "turn":
        if not any(spec.axis):
            raise UserError("trajectory.orientation.axis: must not be zero")
        return Turn(rotation_of(spec.start), tuple(spec.axis), spec.rate)
    return LookAt(tuple(spec.point), position, tuple(spec.up))


def make_disturbances(specs: list[Any], m: int) -> list[Disturbance]:
    """The terms of a validated ``disturbance`` list, each T_dX on m task axes (N)."""
    out: list[Disturbance] = []
    for i, d in enumerate(specs):
        where = f"disturbance.{i}"
        if d.type == "sine":
            out.append(Sine(_vector(d.amplitude, m, f"{where}.amplitude"), d.omega, d.phase))
        elif d.type == "step":
            out.append(Step(_vector(d.value, m, f"{where}.value"), d.t0))
        elif d.type == "constant":
            out.append(Constant(_vector(d.value, m, f"{where}.value")))
        else:
            out.append(WhiteNoise(_vector(d.sigma, m, f"{where}.sigma")))
    return out


def pose_defaults(spec: Any, nominal: Any, q0: np.ndarray) -> Any:
    """A law's force gains on a pose or pointing task (units N, N s/m, N/m, ...) that the
    scenario does not give per axis (its defaults, and one number given for every axis, which
    in N cannot mean the same on a turn in N m): scaled on each task axis a by the nominal arm's
    effective inertia along it, 1 / (J M^-1 J^T)[a, a] (the force that gives a unit
    acceleration there, the other axes free), against the mean of the tool point's three (at
    the start). The robust terms act without M_x, through J M^-1 J^T and its couplings: a
    default in N on an axis of 0.2 kg, or on a wrist's turn of 1e-3 kg m^2, loops (beta
    (J M^-1 J^T)[a, a] dt > 1); so scaled, each axis's default moves it as the position
    default moves the tool point on average."""
    tm = nominal.at(q0, np.zeros_like(q0))
    e = 1.0 / np.diag(tm.J @ np.linalg.solve(tm.M, tm.J.T))
    m = len(e)  # 6, or 5 for a pointed axis
    scale = e / e[:3].mean()
    updates: dict[str, Any] = {}
    for name, info in type(spec).model_fields.items():
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        value = getattr(spec, name)
        if value is None or not str(extra.get("unit", "")).startswith("N"):
            continue
        arr = np.asarray(value, dtype=float)
        if name in spec.model_fields_set and arr.ndim != 0:  # given per axis: as given
            continue
        if arr.ndim == 0:
            arr = np.full(m, float(arr))
        if arr.shape == (m,):
            updates[name] = (arr * scale).tolist()
        elif arr.shape == (m, m):
            updates[name] = (arr * scale[:, None]).tolist()
    return spec.model_copy(update=updates)


def _sensor_noise(noise: Any, n: int, arm: BuiltArm, rng: np.random.Generator
                  ) -> tuple[np.ndarray, ...] | None:
    """(x, xd, q, qd) measurement noise per control step, (n, m), (n, m), (n, joints) twice,
    from one draw of the seed's generator; None when every sigma is 0."""
    sigmas = (noise.tip_position, noise.tip_velocity, noise.joint_position,
              noise.joint_velocity)
    if not any(sigmas):
        return None
    widths = (arm.m, arm.m, arm.n, arm.n)
    z = rng.standard_normal((n, sum(widths)))
    cuts = np.cumsum((0, *widths))
    return tuple(z[:, a:b] * s for a, b, s in zip(cuts[:-1], cuts[1:], sigmas, strict=True))


def _torque_limit(limit: Any, n: int) -> np.ndarray | None:
    if limit is None:
        return None
    arr = np.full(n, float(limit)) if np.ndim(limit) == 0 else np.asarray(limit, dtype=float)
    if arr.shape != (n,):
        raise UserError(f"plant.torque_limit: give one number or {n} (one per joint)")
    return arr


def build(scn: Scenario) -> Setup:
    """Plain objects for ``simulate``, the scenario checked first (``UserError`` naming the
    field: its arm, its vectors, its path, its start, its gains)."""
    source = source_of(scn)
    arm = source.build(scn)
    trajectory = make_trajectory(scn.trajectory, arm.m, scn.task_axis)
    if scn.task_axis is not None:  # a pointed axis's rows are in the target's frame
        arm.nominal.set_target(trajectory.frames(np.zeros(1))[0])  # type: ignore[attr-defined]
    events = tuple(PayloadEvent(ev.t, arm.payload(ev.grasp, f"plant.events.{i}.grasp"),
                                ev.update_nominal) for i, ev in enumerate(scn.plant.events))
    q0 = source.initial_q(scn, trajectory, arm)  # and the path checked from there
    qd0 = np.zeros(arm.n) if scn.initial.qd is None else np.asarray(scn.initial.qd, dtype=float)
    if qd0.shape != (arm.n,):
        raise UserError(f"initial.qd: give {arm.n} joint velocities")
    spec = pose_defaults(scn.controller, arm.nominal, q0) if scn.task != "position" else \
        scn.controller
    try:
        controller = law_of(scn).from_spec(
            spec, nominal=arm.nominal, dt=scn.dt, nominal_payload=arm.nominal_payload,
            posture=q0 if arm.posture_from_start else None)
    except ValueError as exc:
        raise UserError(f"controller.{exc}") from None
    n = round(scn.duration / scn.dt) + 1
    rng = np.random.default_rng(scn.seed)  # the disturbance's draws, then the sensor noise's
    T_dX = total_disturbance(make_disturbances(scn.disturbance, arm.m), np.arange(n) * scn.dt,
                             rng, arm.m)
    q = scn.noise.quantization
    return Setup(
        plant=arm.plant, controller=controller, trajectory=trajectory,
        duration=scn.duration, dt=scn.dt, q0=q0, qd0=qd0, T_dX=T_dX,
        sensor_noise=_sensor_noise(scn.noise, n, arm, rng), substeps=scn.plant.substeps,
        torque_limit=_torque_limit(scn.plant.torque_limit, arm.n),
        feedback=scn.controller.feedback, events=events, max_error=scn.max_error,
        name=scn.name, control_delay=scn.plant.control_delay,
        quantization=(q.joint_position, q.tip_position),
        info={"seed": scn.seed, **arm.info, "controller_spec": spec,
              **({"task": scn.task_kind} if scn.task != "position" else {})})


def run(scn: Scenario, *, progress=None, backend: str | None = None,
        engine: str = "auto") -> RunResult:
    """Build and simulate a scenario (optionally on another plant ``backend`` of the paper's
    arm). ``engine``: "auto" (the compiled engine where ``engine_support`` allows, else the
    readable loop), "compiled" or "readable"."""
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}")
    if backend is not None and backend != scn.plant.backend:
        scn = scn.model_copy(update={"plant": scn.plant.model_copy(update={"backend": backend})})
        try:
            source_of(scn).refuse_foreign_keys(scn)
        except ValueError as exc:
            raise UserError(f"--backend {backend}: {exc}") from None
    setup = build(scn)
    try:
        result = simulate(**setup.simulate_kwargs(), progress=progress, engine=engine)
    except ValueError as exc:
        if str(exc).startswith("engine compiled:"):
            raise UserError(str(exc)) from None
        raise
    return annotate(result, setup)


def annotate(result: RunResult, setup: Setup) -> RunResult:
    """Add what the log records about the setup to ``result.info`` (also for batched runs)."""
    result.info.update(setup.info)
    result.info["adaptive_parameters"] = setup.controller.adaptive_parameters
    result.info["fuzzy_rules"] = setup.controller.fuzzy_rules
    if getattr(setup.plant, "model_xml", None):
        result.info["model_xml"] = setup.plant.model_xml
    return result


def make_controller(scn: Scenario) -> TaskSpaceController:
    """The law of a scenario as its run builds it, on its arm's nominal model."""
    return build(scn).controller
