"""The scenario file schema, one for every arm: every key, its unit, its default, validated
before anything runs.

A scenario is YAML with the top-level keys ``name``, ``description``, ``duration``, ``dt``,
``plant``, ``nominal``, ``controller``, ``trajectory``, ``initial``, ``disturbance``, ``noise``,
``seed``, ``log``, ``max_error``. Unknown keys are errors. ``plant.arm`` names the arm (default
``two_link_elbow``, the paper's; a shipped arm or ``{mjcf, tool, joints}``); what differs
between arms (its own keys, such as the paper arm's ``L1`` ... ``m2``, and its defaults: the
paper's values for the paper's arm, Table 1, Table 2, T_dX = 5 sin t) the arm's source says
(``afsmc.scenario.sources``). Vectors of the task space have m entries, of the joint space n:
the numbers are checked against the arm when it is built. Reading files and ``--set``
overrides: ``afsmc.scenario.files``.
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, Field, SerializeAsAny, create_model, model_validator

from afsmc.control.base import TaskSpaceController
from afsmc.control.registry import Imports, resolve_law
from afsmc.control.spec import Finite, LawSpec, NonNeg, Pos, Strict

__all__ = ["Scenario", "law_model", "law_of", "scenario_model", "validate_scenario",
           "validated_law"]

Vec = Annotated[list[Finite], Field(min_length=2, max_length=3)]  # m numbers, m = 2 or 3
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
#: a force on every task axis: m numbers (a pose's: a force (N) and a torque (N m), m = 6)
TaskVec = Annotated[list[Finite], Field(min_length=2, max_length=6)]
PerJoint = NonNeg | list[NonNeg]  # one number for every joint, or n


# ------------------------------------------------------------------ arm and plant
class ArmFile(Strict):
    """An MJCF file: its ``tool`` (site or body) and optionally the driven ``joints``."""

    mjcf: str
    tool: str
    joints: list[str] | None = None


class PayloadSpec(Strict):
    """A grasped object: a point mass ``mass`` (kg) at ``offset`` (m) from the grasp point, in
    the grasp frame (the paper arm's link-2 tip [along the link, across it]; an MJCF arm's tool
    frame [x, y, z]); default: at the grasp point."""

    mass: NonNeg
    offset: Vec | None = None


class Event(Strict):
    """At time ``t`` (s): ``grasp`` a payload, or ``release: true``. ``update_nominal``: the
    controller's model learns of it too (default false: only the plant changes)."""

    t: NonNeg
    grasp: PayloadSpec | None = None
    release: bool = False
    update_nominal: bool = False

    @model_validator(mode="after")
    def _one_action(self) -> Event:
        if (self.grasp is None) == (not self.release):
            raise ValueError("give exactly one of grasp: {...} or release: true")
        return self


class PlantSpec(Strict):
    """The true arm and how it is simulated: ``arm``; ``payload`` held from t = 0, ``events``;
    ``torque_limit`` (N m, one or n numbers); ``substeps`` physics steps per control period;
    ``control_delay`` (whole control periods); the effects the controller's model never
    contains, added to what the model declares per joint (one number or n): viscous
    ``joint_damping`` (N m s/rad), ``joint_friction`` (N m, MuJoCo's frictionloss) and
    ``armature`` (kg m^2, rotor inertia). The paper arm's own keys: link lengths ``L1``, ``L2``
    (m), point masses ``m1``, ``m2`` (kg), gravity ``g`` (m/s^2), ``links`` (point, or rod:
    mass at L/2, inertia m L^2/12 about it) and ``backend`` (mujoco, or analytic: its closed
    forms integrated)."""

    arm: str | ArmFile = "two_link_elbow"
    L1: Pos | None = None
    L2: Pos | None = None
    m1: Pos | None = None
    m2: Pos | None = None
    g: Pos | None = None
    links: Literal["point", "rod"] | None = None
    backend: Literal["mujoco", "analytic"] = "mujoco"
    substeps: Annotated[int, Field(ge=1, le=1000)] = 1
    torque_limit: Pos | list[Pos] | None = None
    payload: PayloadSpec | None = None
    events: list[Event] = []
    joint_damping: PerJoint = 0.0
    joint_friction: PerJoint = 0.0
    armature: PerJoint = 0.0
    control_delay: Annotated[int, Field(ge=0, le=1000)] = 0


class BodyEstimate(Strict):
    """One body's estimate, on top of the global scales: its mass, its inertia, its lengths (its
    children's positions, centre of mass, sites and geoms: the link it carries) and an offset
    of its centre of mass (m, body frame)."""

    mass_scale: Pos = 1.0
    inertia_scale: Pos = 1.0
    length_scale: Pos = 1.0
    com_offset: Vec3 = [0.0, 0.0, 0.0]


class NominalSpec(Strict):
    """The controller's model: the arm's with masses, inertias and lengths scaled (globally
    and per body in ``bodies``), centres of mass moved, and the payload it believes held. The
    paper arm's own keys: its estimates ``L1``, ``L2``, ``m1``, ``m2``, ``g`` (Table 1, right
    column; L2_hat printed "0.9 kg" is 0.9 m), which the scales multiply."""

    L1: Pos | None = None
    L2: Pos | None = None
    m1: Pos | None = None
    m2: Pos | None = None
    g: Pos | None = None
    mass_scale: Pos = 1.0
    inertia_scale: Pos = 1.0
    length_scale: Pos = 1.0
    bodies: dict[str, BodyEstimate] = {}
    payload: PayloadSpec | None = None


# ------------------------------------------------------------ trajectory, initial, disturbance
class Rotation(Strict):
    """An orientation: ``rpy`` (degrees; R = Rz(yaw) Ry(pitch) Rx(roll)) or ``quaternion``
    (w, x, y, z)."""

    rpy: Vec3 | None = None
    quaternion: Annotated[list[Finite], Field(min_length=4, max_length=4)] | None = None

    @model_validator(mode="after")
    def _one(self) -> Rotation:
        if (self.rpy is None) == (self.quaternion is None):
            raise ValueError("give exactly one of rpy: [roll, pitch, yaw] or quaternion: "
                             "[w, x, y, z]")
        if self.quaternion is not None and not any(self.quaternion):
            raise ValueError("quaternion: must not be zero")
        return self


class FixedOrientationSpec(Strict):
    type: Literal["fixed"]
    rotation: Rotation


class SlerpSpec(Strict):
    type: Literal["slerp"]
    start: Rotation
    goal: Rotation
    move_time: Pos  # s, a minimum-jerk time law
    t0: NonNeg = 0.0


class TurnSpec(Strict):
    type: Literal["turn"]
    start: Rotation
    axis: Vec3  # world frame
    rate: Finite  # rad/s


class LookAtSpec(Strict):
    type: Literal["look_at"]
    point: Vec3  # m, world: the tool's z axis points at it
    up: Vec3 = [0.0, 0.0, 1.0]


OrientationSpec = Annotated[FixedOrientationSpec | SlerpSpec | TurnSpec | LookAtSpec,
                            Field(discriminator="type")]


class TrajectoryBase(Strict):
    """How close to a singular pose the path may come: the paper arm's ``singularity_margin``
    (min |sin q2|), an MJCF arm's ``manipulability_margin`` (m, the smallest singular value of
    J); each arm's default is its source's."""

    singularity_margin: Annotated[float, Field(gt=0, lt=1)] | None = None
    manipulability_margin: NonNeg | None = None
    orientation: OrientationSpec | None = None  # the tool's, for task: pose


class CircleSpec(TrajectoryBase):
    type: Literal["circle"]
    centre: Vec = [1.0, 0.5]  # m
    radius: Pos = 0.3  # m
    period: Pos = 6.283185307179586  # s
    phase: Finite = 0.0  # rad
    normal: Vec3 = [0.0, 0.0, 1.0]  # of the circle's plane, when m = 3


class FigureEightSpec(TrajectoryBase):
    type: Literal["figure_eight"]
    centre: Vec = [1.0, 0.5]
    amplitude: Annotated[list[Pos], Field(min_length=2, max_length=2)] = [0.3, 0.15]
    period: Pos = 8.0
    normal: Vec3 = [0.0, 0.0, 1.0]


class MinimumJerkSpec(TrajectoryBase):
    type: Literal["minimum_jerk"]
    start: Vec
    goal: Vec
    move_time: Pos  # s
    t0: NonNeg = 0.0


class HoldSpec(TrajectoryBase):
    type: Literal["hold"]
    point: Vec


TrajectorySpec = Annotated[
    CircleSpec | FigureEightSpec | MinimumJerkSpec | HoldSpec, Field(discriminator="type")
]


class Initial(Strict):
    """The initial state: joint angles ``q`` (rad; default all zero), then the tool moved to
    X_d(0) + ``tip_offset`` (m) by inverse kinematics from q; ``tip_offset`` defaults to the
    arm source's when q is not given (the paper arm's [0.02, -0.02]; else on the path). On the
    paper arm the inverse kinematics is its closed form with sign(sin q2) = ``elbow``, used
    only when q is not given. Velocities ``qd`` (rad/s, default 0)."""

    q: list[Finite] | None = None
    tip_offset: Vec | None = None
    elbow: Literal[1, -1] | None = None
    qd: list[Finite] | None = None


class SineSpec(Strict):
    type: Literal["sine"]
    amplitude: TaskVec = [5.0, 5.0]  # N
    omega: Finite = 1.0  # rad/s
    phase: Finite = 0.0


class StepSpec(Strict):
    type: Literal["step"]
    value: TaskVec
    t0: NonNeg


class ConstantSpec(Strict):
    type: Literal["constant"]
    value: TaskVec


class NoiseDisturbanceSpec(Strict):
    type: Literal["noise"]
    sigma: Annotated[list[NonNeg], Field(min_length=2, max_length=6)]


DisturbanceSpec = Annotated[
    SineSpec | StepSpec | ConstantSpec | NoiseDisturbanceSpec, Field(discriminator="type")
]


class Quantization(Strict):
    """Resolution of the position measurements (0 = none): encoder steps of the joint angles
    (rad) and of the tip sensor (m). Applied after the noise."""

    joint_position: NonNeg = 0.0  # rad
    tip_position: NonNeg = 0.0  # m


class Noise(Strict):
    """Standard deviations of Gaussian measurement noise, drawn from the scenario seed, and
    the measurement's ``quantization``."""

    tip_position: NonNeg = 0.0  # m
    tip_velocity: NonNeg = 0.0  # m/s
    joint_position: NonNeg = 0.0  # rad
    joint_velocity: NonNeg = 0.0  # rad/s
    quantization: Quantization = Quantization()


class Log(Strict):
    """MCAP logging: one data message every ``every`` control steps; /tf, /scene at
    ``viewer_rate`` Hz; ``path`` (default logs/<name>.mcap)."""

    every: Annotated[int, Field(ge=1)] = 1
    viewer_rate: Annotated[float, Field(gt=0, le=1000)] = 50.0
    path: str | None = None


class Scenario(Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    duration: Annotated[float, Field(gt=0, le=3600, allow_inf_nan=False)] = 10.0  # s
    dt: Annotated[float, Field(gt=0, le=0.01, allow_inf_nan=False)] = 0.0005  # s
    plant: PlantSpec = PlantSpec()
    nominal: NominalSpec = NominalSpec()
    controller: SerializeAsAny[LawSpec]  # the law's own Spec: see validate_scenario
    trajectory: TrajectorySpec = CircleSpec(type="circle")
    initial: Initial = Initial()
    disturbance: list[DisturbanceSpec] = [SineSpec(type="sine")]
    noise: Noise = Noise()
    seed: Annotated[int, Field(ge=0)] = 0
    log: Log = Log()
    max_error: Pos = 0.5  # m: a larger tracking error ends the run as diverged
    task: Literal["position", "pose"] = "position"  # pose: the tool's orientation too (m = 6)

    @model_validator(mode="before")
    @classmethod
    def _arm_defaults(cls, raw: Any) -> Any:
        """The defaults of the arm that ``plant.arm`` names (its source's)."""
        from afsmc.scenario.sources import source_of

        return source_of(raw).with_defaults(raw) if isinstance(raw, dict) else raw

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        from afsmc.scenario.sources import source_of

        steps = self.duration / self.dt
        if steps > 2e7:
            raise ValueError(f"duration/dt = {steps:.3g} steps is more than 2e7")
        for i, ev in enumerate(self.plant.events):
            if ev.t > self.duration:
                raise ValueError(
                    f"plant.events.{i}.t: {ev.t:g} s is after the end of the run "
                    f"({self.duration:g} s)"
                )
        if (self.task == "pose") != (self.trajectory.orientation is not None):
            raise ValueError("trajectory.orientation: give it with task: pose, and only then"
                             if self.task == "position" else
                             "task: pose needs trajectory.orientation (fixed, slerp, turn or "
                             "look_at)")
        source_of(self).refuse_foreign_keys(self)
        return self


_LAWS: dict[type, type] = {}  # law_model's models -> the law each was made with
_M = TypeVar("_M", bound=BaseModel)


@functools.cache
def law_model(base: type[_M], law: Any, spec: Any = None) -> type[_M]:
    """``base`` (a scenario schema) with ``controller`` validated by ``spec`` (default
    ``law.Spec``); the model remembers the law it was made with (``validated_law``)."""
    model = create_model(f"{base.__name__}_{law.__name__}", __base__=base,
                         controller=(law.Spec if spec is None else spec, ...))
    _LAWS[model] = law
    return model


def validated_law(scn: BaseModel) -> type | None:
    """The law a scenario from ``law_model`` was validated with (None: another model)."""
    return _LAWS.get(type(scn))


def scenario_model(law: type[TaskSpaceController], arm: Any = "two_link_elbow"
                   ) -> type[Scenario]:
    """The scenario schema with ``controller`` validated by ``law.Spec`` with the defaults of
    the law on ``arm`` (the paper arm's: its paper defaults, Table 2)."""
    from afsmc.scenario.sources import source_of

    return law_model(Scenario, law, source_of({"plant": {"arm": arm}}).law_spec(law))


def law_of(scn: Scenario) -> type[TaskSpaceController]:
    """The law a validated scenario was validated with: building it never resolves (nor
    imports) ``controller.type`` a second time."""
    law = validated_law(scn)
    return law if law is not None else resolve_law(scn.controller.type)


def validate_scenario(raw: dict[str, Any], *, imports: Imports = False) -> Scenario:
    """Validate a parsed scenario: the law that ``controller.type`` names (built-in, registered
    or ``package.module:Class``) gives the schema of the ``controller`` section, with its
    defaults on the scenario's arm. An import path is imported only when ``imports`` allows it
    (``afsmc.control.registry``).

    Raises pydantic's ``ValidationError``, or ``afsmc.control.registry.UnknownLaw``.
    """
    ctrl = raw.get("controller")
    if isinstance(ctrl, dict) and isinstance(ctrl.get("type"), str):
        law = resolve_law(ctrl["type"], imports=imports)
        plant = raw.get("plant")
        arm = plant.get("arm", "two_link_elbow") if isinstance(plant, dict) else "two_link_elbow"
        key = arm if isinstance(arm, str) else "mjcf"  # an MJCF file: the generic defaults
        return scenario_model(law, key).model_validate(raw)
    return Scenario.model_validate(raw)  # no law named: the schema says what is missing
