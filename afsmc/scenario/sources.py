"""An arm as a source of a model: the one module that knows which kind of arm a scenario
names, and what differs between kinds.

``plant.arm`` names the paper's ``two_link_elbow`` (the default), another shipped arm or an MJCF
file. What the kinds share (paths, disturbances, noise, events, limits, the law) is built once
by ``afsmc.scenario.build``; what differs is asked of the source ``source_of`` gives:

- its own keys and defaults (``with_defaults``, ``refuse_foreign_keys``): the paper arm's
  ``L1``, ``L2``, ``m1``, ``m2``, ``g``, ``links``, ``backend: analytic``, ``elbow`` and
  ``singularity_margin``, defaulting to Table 1 and Table 2; an MJCF arm's model comes from its
  file, its path margin is a manipulability margin, its run lasts 4 s with no disturbance;
- its plant and nominal model (``build``): the paper arm's closed-form parameters (its MJCF
  built from them), an MJCF arm's file compiled and mis-estimated per body;
- its start and path checks (``initial_q``, ``check_path``): closed-form inverse kinematics and
  |sin q2| on the paper arm, numerical ones and the smallest singular value of J on any other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from afsmc.errors import UserError

__all__ = ["MJCF_ARM", "PAPER_ARM", "BuiltArm", "nominal_params", "payload_of", "source_of",
           "true_params"]

PAPER_ARM_NAME = "two_link_elbow"
PREFLIGHT_SAMPLES = 201
_REACHED: dict[tuple, str] = {}  # the reach checks made in this process: "" or the refusal


@dataclass
class BuiltArm:
    """A source's plant and the controller's model of it, as plain objects.

    ``nominal``: what a law's ``from_spec`` takes as its model; ``payload``: a schema payload
    as the plant's payload type; ``m`` task axes, ``n`` joints; ``info``: what the log records.
    """

    plant: Any
    nominal: Any
    payload: Any
    m: int
    n: int
    nominal_payload: Any = None
    posture_from_start: bool = False  # the posture term holds the start when the Spec has none
    info: dict[str, Any] = field(default_factory=dict)


def _arm_of(scn: Any) -> Any:
    plant = scn.get("plant") if isinstance(scn, dict) else getattr(scn, "plant", None)
    if isinstance(plant, dict):
        return plant.get("arm", PAPER_ARM_NAME)
    return getattr(plant, "arm", PAPER_ARM_NAME)


def source_of(scn: Any) -> PaperArm | MjcfArm:
    """The source of the arm that a scenario (raw or validated) names in ``plant.arm``."""
    return PAPER_ARM if _arm_of(scn) == PAPER_ARM_NAME else MJCF_ARM


def _fill(raw: dict[str, Any], key: str, defaults: dict[str, Any]) -> dict[str, Any]:
    """``raw`` with ``defaults`` under its mapping ``key`` (a section that is not a mapping
    is left for the schema to refuse)."""
    section = raw.get(key, {})
    if not isinstance(section, dict):
        return raw
    return {**raw, key: {**defaults, **{k: v for k, v in section.items() if v is not None}}}


def _per_joint(value: Any, n: int, where: str) -> tuple[float, ...]:
    arr = np.full(n, float(value)) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise UserError(f"{where}: give one number or {n} (one per joint)")
    return tuple(float(v) for v in arr)


def _offset(spec: Any, m: int, where: str) -> tuple[float, ...]:
    if spec.offset is None:
        return (0.0,) * m
    if len(spec.offset) != m:
        raise UserError(f"{where}.offset: give {m} numbers (the grasp frame's axes)")
    return tuple(float(v) for v in spec.offset)


# ---------------------------------------------------------------- the paper's two-link arm
class PaperArm:
    """The paper's two-link elbow arm: point masses at the link ends, its own parameters."""

    name = PAPER_ARM_NAME
    TRUE: ClassVar = {"L1": 1.0, "L2": 0.8, "m1": 5.0, "m2": 4.0, "g": 9.8}  # Table 1
    NOMINAL: ClassVar = {"L1": 1.1, "L2": 0.9, "m1": 4.5, "m2": 3.5, "g": 9.8}  # estimates
    BODIES = ("link1", "link2")

    def with_defaults(self, raw: dict[str, Any]) -> dict[str, Any]:
        raw = _fill(raw, "plant", {**self.TRUE, "links": "point"})
        raw = _fill(raw, "nominal", self.NOMINAL)
        ini = raw.get("initial", {})
        if isinstance(ini, dict) and ini.get("q") is None:
            raw = _fill(raw, "initial", {"tip_offset": [0.02, -0.02]})
        raw = _fill(raw, "initial", {"elbow": 1})
        return _fill(raw, "trajectory", {"type": "circle", "singularity_margin": 0.2})

    def refuse_foreign_keys(self, scn: Any) -> None:
        if scn.task != "position":
            raise ValueError(f"task: {scn.task_kind}: the paper's arm has two joints and "
                             "tracks a point in its plane")
        if scn.trajectory.manipulability_margin is not None:
            raise ValueError("trajectory.manipulability_margin: an MJCF arm's; the paper's arm "
                             "keeps |sin q2| >= trajectory.singularity_margin")
        nom = scn.nominal
        if nom.inertia_scale != 1.0:
            raise ValueError("nominal.inertia_scale: the paper arm's model has point masses "
                             "(no inertia to scale)")
        for body, est in nom.bodies.items():
            if body not in self.BODIES:
                raise ValueError(f"nominal.bodies.{body}: the paper's arm has the bodies "
                                 f"{', '.join(self.BODIES)}")
            if est.inertia_scale != 1.0 or any(est.com_offset):
                raise ValueError(f"nominal.bodies.{body}: the paper arm's model has point "
                                 "masses at the link ends (mass_scale and length_scale only)")

    def law_spec(self, law: type) -> type:
        from afsmc.control.spec import paper_defaults

        return paper_defaults(law.Spec)

    def payload(self, spec: Any, where: str = "plant.payload") -> Any:
        from afsmc.arm.params import Payload

        if spec is not None and spec.size is not None:
            raise UserError(f"{where}.size: the paper's arm holds a point mass (an MJCF arm's "
                            "payload may have a size)")
        return None if spec is None else Payload(spec.mass, _offset(spec, 2, where))

    def build(self, scn: Any) -> BuiltArm:
        from afsmc.arm.params import InvalidParameter, PlantEffects
        from afsmc.sim.plant import make_plant

        p = scn.plant
        try:
            true = true_params(scn)
            effects = PlantEffects(
                joint_damping=_per_joint(p.joint_damping, 2, "plant.joint_damping"),
                joint_friction=_per_joint(p.joint_friction, 2, "plant.joint_friction"),
                armature=_per_joint(p.armature, 2, "plant.armature"), links=p.links)
        except InvalidParameter as exc:
            raise UserError(f"plant.{exc}") from None
        effects = None if effects == PlantEffects() else effects
        if effects is not None and effects.has_friction and p.backend == "analytic":
            raise UserError("plant.joint_friction: the analytic backend cannot model friction "
                            "loss (a constraint force in MuJoCo); use backend mujoco")
        payload0 = self.payload(p.payload)
        plant = make_plant(p.backend, true, timestep=scn.dt / p.substeps, payload=payload0,
                           effects=effects)
        return BuiltArm(plant, nominal_params(scn), self.payload, 2, 2,
                        nominal_payload=self.payload(scn.nominal.payload, "nominal.payload"),
                        info={"backend": p.backend, "arm": true.as_dict(),
                              "payload0": _payload_info(payload0)})

    def initial_q(self, scn: Any, trajectory: Any, arm: BuiltArm) -> np.ndarray:
        """The path checked (reachable, |sin q2| >= the margin, for every payload held),
        then the start: ``initial.q`` when given (the closed form needs no posture to start
        from), else the tool at X_d(0) + tip_offset in closed form."""
        from afsmc.arm import kinematics as kin

        self.check_path(scn, trajectory, arm)
        ini = scn.initial
        q0 = np.zeros(2) if ini.q is None else np.asarray(ini.q, dtype=float)
        if q0.shape != (2,):
            raise UserError("initial.q: give 2 joint angles")
        if ini.q is not None or ini.tip_offset is None:  # q given: the start itself
            return q0
        x0 = trajectory.at(0.0)[0] + _vector(ini.tip_offset, 2, "initial.tip_offset")
        try:
            return kin.inverse_kinematics(x0, true_params(scn), arm.plant.payload,
                                          elbow=ini.elbow)
        except kin.Unreachable as exc:
            raise UserError(f"initial.tip_offset: {exc}") from None

    def check_path(self, scn: Any, trajectory: Any, arm: BuiltArm) -> None:
        from afsmc.sim.trajectories import PathError
        from afsmc.sim.trajectories import check_path as check

        held = (arm.plant.payload, *(self.payload(ev.grasp, f"plant.events.{i}.grasp")
                                     for i, ev in enumerate(scn.plant.events)))
        try:
            check(trajectory, true_params(scn), duration=scn.duration,
                  min_sin_q2=scn.trajectory.singularity_margin, payloads=held)
        except PathError as exc:
            raise UserError(f"trajectory: {exc}") from None


def _scaled(scn: Any, key: str, body: str, scale: str) -> float:
    """A paper-arm estimate times its global and its body's scale (1 x 1 when none: exact)."""
    est = scn.nominal.bodies.get(body)
    return getattr(scn.nominal, key) * getattr(scn.nominal, scale) * (
        1.0 if est is None else getattr(est, scale))


def true_params(scn: Any) -> Any:
    """The paper arm's true parameters (its ``plant`` keys) as ``ArmParams``."""
    from afsmc.arm.params import ArmParams

    p = scn.plant
    return ArmParams(L1=p.L1, L2=p.L2, m1=p.m1, m2=p.m2, g=p.g)


def nominal_params(scn: Any) -> Any:
    """The paper arm's nominal parameters: its ``nominal`` keys times the scales."""
    from afsmc.arm.params import ArmParams

    return ArmParams(L1=_scaled(scn, "L1", "link1", "length_scale"),
                     L2=_scaled(scn, "L2", "link2", "length_scale"),
                     m1=_scaled(scn, "m1", "link1", "mass_scale"),
                     m2=_scaled(scn, "m2", "link2", "mass_scale"), g=scn.nominal.g)


def payload_of(spec: Any) -> Any:
    """A paper-arm payload of the schema as ``afsmc.arm.params.Payload`` (None: none)."""
    return PAPER_ARM.payload(spec)


def _payload_info(payload: Any) -> dict[str, Any] | None:
    return None if payload is None else {"mass": payload.mass, "offset": list(payload.offset)}


def _vector(value: Any, m: int, where: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (m,):
        raise UserError(f"{where}: give {m} numbers (the arm's task space has {m} axes)")
    return arr


# ---------------------------------------------------------------- an arm from an MJCF
class MjcfArm:
    """Any other arm: a shipped MJCF or a file, its nominal model the file mis-estimated."""

    OWN_KEYS_OF_PAPER_ARM = ("L1", "L2", "m1", "m2", "g")

    def with_defaults(self, raw: dict[str, Any]) -> dict[str, Any]:
        raw = {"duration": 4.0, "disturbance": [], **raw}
        tr = raw.get("trajectory")
        if isinstance(tr, dict):
            raw = _fill(raw, "trajectory", {"manipulability_margin": 0.02})
        return raw

    def refuse_foreign_keys(self, scn: Any) -> None:
        arm = scn.plant.arm if isinstance(scn.plant.arm, str) else "this arm"
        why = f"a key of the paper's two_link_elbow arm; {arm}'s model comes from its MJCF"
        for section in ("plant", "nominal"):
            for key in (*self.OWN_KEYS_OF_PAPER_ARM, "links"):
                if getattr(getattr(scn, section), key, None) is not None:
                    raise ValueError(f"{section}.{key}: {why}")
        if scn.plant.backend != "mujoco":
            raise ValueError(f"plant.backend: {scn.plant.backend} is the paper arm's closed-form "
                             f"plant; {arm} runs on MuJoCo")
        if scn.trajectory.singularity_margin is not None:
            raise ValueError("trajectory.singularity_margin: the paper arm's |sin q2|; an "
                             "MJCF arm keeps trajectory.manipulability_margin")
        if scn.initial.elbow is not None:
            raise ValueError("initial.elbow: the paper arm's closed-form inverse kinematics; "
                             "an MJCF arm starts from initial.q")

    def law_spec(self, law: type) -> type:
        return law.Spec

    def payload(self, spec: Any, where: str = "plant.payload") -> Any:
        from afsmc.arm.estimate import Payload3

        return None if spec is None else Payload3(
            float(spec.mass), _offset(spec, 3, where),
            None if spec.size is None else tuple(float(v) for v in spec.size))

    def build(self, scn: Any) -> BuiltArm:
        from afsmc.arm.chain import Chain, arm_source
        from afsmc.arm.estimate import Misestimate, arm_spec
        from afsmc.arm.params import PlantEffects
        from afsmc.arm.task_model import NominalArm
        from afsmc.sim.plant import MjcfPlant

        p = scn.plant
        source = arm_source(p.arm if isinstance(p.arm, str) else p.arm.model_dump())
        payload0 = self.payload(p.payload)
        plant = MjcfPlant(source, timestep=scn.dt / p.substeps, payload=payload0)
        n = plant.chain.n
        effects = PlantEffects(
            joint_damping=_per_joint(p.joint_damping, n, "plant.joint_damping"),
            joint_friction=_per_joint(p.joint_friction, n, "plant.joint_friction"),
            armature=_per_joint(p.armature, n, "plant.armature"))
        if any(effects.joint_damping + effects.joint_friction + effects.armature):
            plant.add_effects(effects)
        if abs(plant.timestep - scn.dt / p.substeps) > 1e-15:
            raise UserError(f"dt: {scn.dt:g} s is not the model's time step")
        est = scn.nominal
        xyz = lambda v: (float(v[0]), float(v[1]), float(v[2]))  # noqa: E731
        misestimate = Misestimate(
            mass_scale=est.mass_scale, inertia_scale=est.inertia_scale,
            length_scale=est.length_scale,
            body_mass_scale=tuple((k, b.mass_scale) for k, b in est.bodies.items()),
            com_offset=tuple((k, xyz(b.com_offset)) for k, b in est.bodies.items()),
            body_length_scale=tuple((k, b.length_scale) for k, b in est.bodies.items()),
            body_inertia_scale=tuple((k, b.inertia_scale) for k, b in est.bodies.items()),
            payload=self.payload(est.payload, "nominal.payload"))
        nominal_spec = arm_spec(source, misestimate=misestimate, timestep=scn.dt)
        nominal_model = nominal_spec.copy().compile()
        try:
            nominal = NominalArm(nominal_model,
                                 Chain.of(nominal_model, source.tool, source.joints),
                                 rcond=scn.controller.regularisation.rcond, spec=nominal_spec,
                                 task=scn.task_kind, axis=scn.task_axis)
        except ValueError as exc:
            raise UserError(str(exc) if str(exc).startswith("task:") else
                            f"controller.{exc}") from None
        return BuiltArm(plant, nominal, self.payload, nominal.m, n, posture_from_start=True,
                        info={"backend": "mujoco", "model_xml": plant.model_xml,
                              "arm_source": source.name, "tool": source.tool,
                              "payload0": _payload_info(payload0)})

    def initial_q(self, scn: Any, trajectory: Any, arm: BuiltArm) -> np.ndarray:
        """The start, ``initial.q`` (default 0) with the tool moved to X_d(0) + tip_offset
        by numerical inverse kinematics, then the path checked from there."""
        ch = arm.plant.chain
        q0 = np.zeros(ch.n) if scn.initial.q is None else np.asarray(scn.initial.q, dtype=float)
        if q0.shape != (ch.n,):
            raise UserError(f"initial.q: give {ch.n} joint angles ({', '.join(ch.joints)})")
        offset = scn.initial.tip_offset
        if offset is None and scn.initial.q is None:
            offset = [0.0] * ch.m  # no posture given: start on the path
        if offset is not None:
            q0 = self._reach_start(arm, ch, trajectory, offset, q0)
        self.check_path(scn, trajectory, arm, q0)
        return q0

    def _reach_start(self, arm: BuiltArm, ch: Any, trajectory: Any, offset: Any,
                     q0: np.ndarray) -> np.ndarray:
        from afsmc.arm.reach import inverse_kinematics

        position = getattr(trajectory, "position", trajectory)  # of a pose: its point
        x0 = position.at(0.0)[0] + _vector(offset, ch.m, "initial.tip_offset")
        q0, err = inverse_kinematics(arm.plant.model, ch, x0, q0)
        if err > 1e-6:
            raise UserError(f"initial.tip_offset: the tool cannot reach X_d(0) + tip_offset "
                            f"from initial.q ({err:.3g} m away)")
        return q0

    def check_path(self, scn: Any, trajectory: Any, arm: BuiltArm, q0: np.ndarray) -> None:
        """Reachable from the start, and a manipulability margin away from singular poses,
        for the bare tool; checked once per arm, path and start in a process (a sweep's samples
        of one path share it)."""
        from afsmc.arm.reach import ReachError, check_reach

        ts = np.linspace(0.0, scn.duration, PREFLIGHT_SAMPLES)
        path = getattr(trajectory, "position", trajectory).sample(ts)[0]
        src = arm.plant.source
        margin = scn.trajectory.manipulability_margin
        margin = 0.02 if margin is None else float(margin)
        frames = trajectory.frames(ts) if hasattr(trajectory, "frames") else None  # a pose's
        axis_frame = getattr(trajectory, "axis_frame", None)
        key = (Path(src.mjcf).read_bytes(), src.tool, src.joints, path.tobytes(),
               np.round(q0, 9).tobytes(), margin, None if frames is None else frames.tobytes(),
               None if axis_frame is None else axis_frame.tobytes())
        if key not in _REACHED:
            try:
                check_reach(arm.plant.model, arm.plant.chain, path, ts, q0, margin=margin,
                            frames=frames, axis_frame=axis_frame)
                found = ""
            except ReachError as exc:
                found = f"trajectory: {exc}"
            if len(_REACHED) >= 64:
                _REACHED.clear()
            _REACHED[key] = found
        if _REACHED[key]:
            raise UserError(_REACHED[key])


PAPER_ARM = PaperArm()
MJCF_ARM = MjcfArm()
