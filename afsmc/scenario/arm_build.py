"""An arm scenario (``ArmScenario``) as plain objects for the loops, checked before it
runs, and the one call that runs it.

``arm_preflight`` refuses, with one line naming the field: an arm the harness cannot drive
(``afsmc.arm.chain``), vectors of the wrong dimension, a nominal model or gains that cannot be
built, and a path the true arm cannot follow from its initial posture or that comes within the
declared manipulability margin of a singular pose (``afsmc.arm.reach``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from afsmc.arm.chain import Chain, arm_source
from afsmc.arm.estimate import Misestimate, Payload3, arm_spec
from afsmc.arm.params import PlantEffects
from afsmc.arm.reach import ReachError, check_reach, inverse_kinematics
from afsmc.arm.task_model import NominalArm
from afsmc.control.base import TaskSpaceController
from afsmc.errors import UserError
from afsmc.scenario.arm_schema import ArmScenario, arm_law_of
from afsmc.sim.batch import simulate_batch
from afsmc.sim.disturbances import Constant, Disturbance, Sine, Step, WhiteNoise, total_disturbance
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.paths import Circle3, FigureEight3, HoldPoint
from afsmc.sim.plant import MjcfPlant
from afsmc.sim.result import RunResult
from afsmc.sim.simulate import simulate
from afsmc.sim.trajectories import Circle, FigureEight, MinimumJerk, Trajectory

__all__ = ["ARM_ENGINES", "ArmSetup", "arm_preflight", "arm_run_of", "build_arm", "run_arm",
           "run_arm_batch"]

PREFLIGHT_SAMPLES = 201
ARM_ENGINES = ("auto", "compiled", "readable")
_REACHED: dict[tuple, str] = {}  # the path checks made in this process: "" or the refusal


@dataclass
class ArmSetup:
    plant: MjcfPlant
    law: TaskSpaceController
    nominal: NominalArm
    trajectory: Trajectory
    q0: np.ndarray
    qd0: np.ndarray
    F_ext: np.ndarray
    events: tuple[PayloadEvent, ...]
    torque_limit: np.ndarray | None
    info: dict[str, Any] = field(default_factory=dict)
    sensor_noise: tuple[np.ndarray, ...] | None = None
    substeps: int = 1
    control_delay: int = 0
    quantization: tuple[float, float] = (0.0, 0.0)
    feedback: str = "sensor"

    def effects(self) -> dict[str, Any]:
        """The loop effects beyond the plant's model, as both loops take them."""
        return {"substeps": self.substeps, "control_delay": self.control_delay,
                "quantization": self.quantization, "feedback": self.feedback}


def _payload(spec) -> Payload3 | None:
    return None if spec is None else Payload3(float(spec.mass), _xyz(spec.offset))


def _vector(value, m: int, where: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (m,):
        raise UserError(f"{where}: give {m} numbers (the arm's task space has {m} axes)")
    return arr


def _xyz(v) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _trajectory(scn: ArmScenario, m: int) -> Trajectory:
    tr = scn.trajectory
    if tr.type == "circle":
        c = _vector(tr.centre, m, "trajectory.centre")
        if m == 2:
            return Circle((float(c[0]), float(c[1])), tr.radius, tr.period, tr.phase)
        return Circle3(_xyz(c), _xyz(tr.normal), tr.radius, tr.period, tr.phase)
    if tr.type == "figure_eight":
        c = _vector(tr.centre, m, "trajectory.centre")
        amp = (float(tr.amplitude[0]), float(tr.amplitude[1]))
        if m == 2:
            return FigureEight((float(c[0]), float(c[1])), amp, tr.period)
        return FigureEight3(_xyz(c), _xyz(tr.normal), amp, tr.period)
    if tr.type == "minimum_jerk":
        return MinimumJerk(tuple(_vector(tr.start, m, "trajectory.start")),
                           tuple(_vector(tr.goal, m, "trajectory.goal")), tr.move_time, tr.t0)
    return HoldPoint(tuple(_vector(tr.point, m, "trajectory.point")))


def _disturbance(scn: ArmScenario, t: np.ndarray, m: int, rng: np.random.Generator
                 ) -> np.ndarray:
    """F_ext (N, m) = -T_dX, the paper's convention: T_dX acts on the plant as -T_dX."""
    terms: list[Disturbance] = []
    for i, d in enumerate(scn.disturbance):
        where = f"disturbance.{i}"
        if d.type == "sine":
            amp = tuple(_vector(d.amplitude, m, f"{where}.amplitude"))
            terms.append(Sine(amp, d.omega, d.phase))
        elif d.type == "step":
            terms.append(Step(tuple(_vector(d.value, m, f"{where}.value")), d.t0))
        elif d.type == "noise":
            terms.append(WhiteNoise(tuple(_vector(d.sigma, m, f"{where}.sigma"))))
        else:
            terms.append(Constant(tuple(_vector(d.value, m, f"{where}.value"))))
    return -total_disturbance(terms, t, rng, m)


def _per_joint(value, n: int, where: str) -> tuple[float, ...]:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)) if np.ndim(value) == 0 else \
        np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise UserError(f"{where}: give one number or {n} (one per joint)")
    return tuple(float(v) for v in arr)


def _effects(scn: ArmScenario, n: int) -> PlantEffects | None:
    p = scn.plant
    effects = PlantEffects(joint_damping=_per_joint(p.joint_damping, n, "plant.joint_damping"),
                           joint_friction=_per_joint(p.joint_friction, n,
                                                     "plant.joint_friction"),
                           armature=_per_joint(p.armature, n, "plant.armature"))
    return None if not any(effects.joint_damping + effects.joint_friction + effects.armature) \
        else effects


def build_arm(scn: ArmScenario) -> ArmSetup:
    """Plain objects for the loops; raises ``UserError`` naming the field."""
    arm = scn.plant.arm
    source = arm_source(arm if isinstance(arm, str) else arm.model_dump())
    payload0 = _payload(scn.plant.payload)
    substeps = scn.plant.substeps
    plant = MjcfPlant(source, timestep=scn.dt / substeps, payload=payload0)
    ch = plant.chain
    effects = _effects(scn, ch.n)
    if effects is not None:
        plant.add_effects(effects)
        ch = plant.chain
    if abs(plant.timestep - scn.dt / substeps) > 1e-15:
        raise UserError(f"dt: {scn.dt:g} s is not the model's time step")
    est = scn.nominal
    misestimate = Misestimate(
        mass_scale=est.mass_scale, inertia_scale=est.inertia_scale,
        length_scale=est.length_scale,
        body_mass_scale=tuple((k, b.mass_scale) for k, b in est.bodies.items()),
        com_offset=tuple((k, _xyz(b.com_offset)) for k, b in est.bodies.items()),
        body_length_scale=tuple((k, b.length_scale) for k, b in est.bodies.items()),
        body_inertia_scale=tuple((k, b.inertia_scale) for k, b in est.bodies.items()),
        payload=_payload(est.payload))
    nominal_spec = arm_spec(source, misestimate=misestimate, timestep=scn.dt)
    nominal_model = nominal_spec.copy().compile()
    try:
        nominal = NominalArm(nominal_model, Chain.of(nominal_model, source.tool, source.joints),
                             rcond=scn.controller.regularisation.rcond, spec=nominal_spec)
    except ValueError as exc:
        raise UserError(f"controller.{exc}") from None
    q0 = np.zeros(ch.n) if scn.initial.q is None else np.asarray(scn.initial.q, dtype=float)
    if q0.shape != (ch.n,):
        raise UserError(f"initial.q: give {ch.n} joint angles ({', '.join(ch.joints)})")
    qd0 = np.zeros(ch.n) if scn.initial.qd is None else np.asarray(scn.initial.qd, dtype=float)
    if qd0.shape != (ch.n,):
        raise UserError(f"initial.qd: give {ch.n} joint velocities")
    trajectory = _trajectory(scn, ch.m)
    offset = scn.initial.tip_offset
    if offset is None and scn.initial.q is None:
        offset = [0.0] * ch.m  # no posture given: start on the path
    if offset is not None:
        x0 = trajectory.at(0.0)[0] + _vector(offset, ch.m, "initial.tip_offset")
        q0, err = inverse_kinematics(plant.model, ch, x0, q0)
        if err > 1e-6:
            raise UserError(f"initial.tip_offset: the tool cannot reach X_d(0) + tip_offset "
                            f"from initial.q ({err:.3g} m away)")
    try:
        law = arm_law_of(scn).from_spec(scn.controller, nominal=nominal, dt=scn.dt, posture=q0)
    except ValueError as exc:
        raise UserError(f"controller.{exc}") from None
    n = round(scn.duration / scn.dt) + 1
    t = np.arange(n) * scn.dt
    limit = scn.plant.torque_limit
    events = tuple(PayloadEvent(ev.t, _payload(ev.grasp), ev.update_nominal)
                   for ev in scn.plant.events)
    info = {"seed": scn.seed, "backend": "mujoco", "model_xml": plant.model_xml,
            "arm_source": source.name, "tool": source.tool,
            "payload0": None if payload0 is None else {"mass": payload0.mass,
                                                       "offset": list(payload0.offset)},
            "adaptive_parameters": law.adaptive_parameters,
            "fuzzy_rules": law.fuzzy_rules}
    rng = np.random.default_rng(scn.seed)  # the disturbance's draws, then the sensor noise's
    F_ext = _disturbance(scn, t, ch.m, rng)
    q = scn.noise.quantization
    return ArmSetup(plant, law, nominal, trajectory, q0, qd0, F_ext,
                    events, None if limit is None else np.broadcast_to(
                        np.asarray(limit, dtype=float), (ch.n,)).copy(), info,
                    _noise(scn, n, ch.m, ch.n, rng), substeps,
                    scn.plant.control_delay, (q.joint_position, q.tip_position),
                    scn.controller.feedback)


def _noise(scn: ArmScenario, n: int, m: int, joints: int, rng: np.random.Generator
           ) -> tuple[np.ndarray, ...] | None:
    """(x, xd, q, qd) measurement noise per control step, seeded; None when all sigmas are 0."""
    sd = scn.noise
    sigmas = (sd.tip_position, sd.tip_velocity, sd.joint_position, sd.joint_velocity)
    if not any(sigmas):
        return None
    return tuple(sigma * rng.standard_normal((n, width))
                 for sigma, width in zip(sigmas, (m, m, joints, joints), strict=True))


def arm_preflight(scn: ArmScenario) -> ArmSetup:
    """``build_arm`` plus the path check: reachable from the initial posture, and a
    manipulability margin away from singular poses, for the bare tool."""
    setup = build_arm(scn)  # an arm it cannot drive: ArmError, a UserError
    ts = np.linspace(0.0, scn.duration, PREFLIGHT_SAMPLES)
    path = setup.trajectory.sample(ts)[0]
    src = setup.plant.source
    # the check depends on the arm's kinematics, the path and the start only (not on the
    # nominal model, the law or the payload): a sweep's samples of one path check it once
    key = (Path(src.mjcf).read_bytes(), src.tool, src.joints, path.tobytes(),
           np.round(setup.q0, 9).tobytes(), float(scn.trajectory.manipulability_margin))
    if key not in _REACHED:
        try:
            check_reach(setup.plant.model, setup.plant.chain, path, ts, setup.q0,
                        margin=scn.trajectory.manipulability_margin)
            found = ""
        except ReachError as exc:
            found = f"trajectory: {exc}"
        if len(_REACHED) >= 64:
            _REACHED.clear()
        _REACHED[key] = found
    if _REACHED[key]:
        raise UserError(_REACHED[key])
    return setup


def run_arm(scn: ArmScenario, *, progress=None, engine: str = "auto") -> RunResult:
    """Check, build and simulate an arm scenario. ``engine``: "auto" (the compiled engine
    where ``engine_support`` allows, else the readable loop), "compiled" or "readable"; the
    choice is ``result.info["arm_engine"]``, and the reason for the readable loop
    ``info["engine_reason"]``."""
    if engine not in ARM_ENGINES:
        raise ValueError(f"engine must be one of {ARM_ENGINES}")
    s = arm_preflight(scn)
    try:
        result = simulate(**arm_run_of(scn, s)[1], progress=progress, engine=engine)
    except ValueError as exc:
        if str(exc).startswith("engine compiled:"):
            raise UserError(str(exc)) from None
        raise
    result.info.update(s.info)
    return result


def run_arm_batch(scns: list[ArmScenario], *, full: bool = True, progress=None
                  ) -> list[RunResult]:
    """Check and build each arm scenario and run them as one batch on the compiled engine
    (``simulate_batch``: one arm, time step and length; ``ValueError`` otherwise)."""
    built = [arm_run_of(scn) for scn in scns]
    results = simulate_batch([run for _, run in built], full=full, progress=progress)
    for (s, _), res in zip(built, results, strict=True):
        res.info.update(s.info)
    return results


def arm_run_of(scn: ArmScenario, setup: ArmSetup | None = None
               ) -> tuple[ArmSetup, dict[str, Any]]:
    """The checked setup of an arm scenario and its run: the arguments of
    ``afsmc.sim.simulate.simulate`` (``batch_key`` says which runs can share a batch)."""
    s = arm_preflight(scn) if setup is None else setup
    return s, dict(plant=s.plant, controller=s.law, trajectory=s.trajectory,
                   duration=scn.duration, dt=scn.dt, q0=s.q0, qd0=s.qd0, T_dX=-s.F_ext,
                   events=s.events, torque_limit=s.torque_limit, max_error=scn.max_error,
                   name=scn.name, sensor_noise=s.sensor_noise, **s.effects())
