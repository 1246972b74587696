"""The scenario schema of any arm (``plant.arm``): a shipped arm or an MJCF file, its nominal
model, an arm law in m task dimensions, 3-D paths.

A scenario whose ``plant`` names an ``arm`` other than the paper's ``two_link_elbow`` is an
``ArmScenario``; without one (or with ``arm: two_link_elbow``) it is the paper's ``Scenario``,
unchanged. Vectors of the task space have m entries (3 for a spatial arm, 2 for a planar one);
the number is checked against the arm when it is built (``arm_build``).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, SerializeAsAny, model_validator

from afsmc.control.base import TaskSpaceController
from afsmc.control.registry import Imports, resolve_law
from afsmc.control.spec import Finite, LawSpec, NonNeg, Pos, Strict
from afsmc.scenario.schema import (
    Log,
    Quantization,
    Scenario,
    law_model,
    validate_scenario,
    validated_law,
)

__all__ = ["AnyScenario", "ArmScenario", "arm_law_of", "arm_scenario_model", "is_arm_scenario",
           "paper_arm_only", "validate_any", "validate_arm_scenario"]

Vec = Annotated[list[Finite], Field(min_length=2, max_length=3)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]


class ArmFile(Strict):
    """An MJCF file: its ``tool`` (site or body) and optionally the driven ``joints``."""

    mjcf: str
    tool: str
    joints: list[str] | None = None


class Payload3Spec(Strict):
    """A point mass (kg) held at ``offset`` (m) from the tool, in the tool frame."""

    mass: NonNeg
    offset: Vec3 = [0.0, 0.0, 0.0]


class ArmEventSpec(Strict):
    t: NonNeg
    grasp: Payload3Spec | None = None
    release: bool = False
    update_nominal: bool = False

    @model_validator(mode="after")
    def _one_action(self) -> ArmEventSpec:
        if (self.grasp is None) == (not self.release):
            raise ValueError("give exactly one of grasp: {...} or release: true")
        return self


class ArmPlantSpec(Strict):
    """The true arm: ``arm`` (a shipped name or {mjcf, tool, joints}), ``payload`` held from
    t = 0, ``events``, ``torque_limit`` (N m, one or n numbers), ``substeps`` physics steps per
    control period, ``control_delay`` (whole control periods), and the effects the
    controller's model never contains, added to what the file declares per joint (one number or
    n): viscous ``joint_damping`` (N m s/rad), ``joint_friction`` (N m, MuJoCo's frictionloss)
    and ``armature`` (kg m^2, rotor inertia)."""

    arm: str | ArmFile
    payload: Payload3Spec | None = None
    events: list[ArmEventSpec] = []
    torque_limit: Pos | list[Pos] | None = None
    substeps: Annotated[int, Field(ge=1, le=1000)] = 1
    control_delay: Annotated[int, Field(ge=0, le=1000)] = 0
    joint_damping: NonNeg | list[NonNeg] = 0.0
    joint_friction: NonNeg | list[NonNeg] = 0.0
    armature: NonNeg | list[NonNeg] = 0.0


class BodyEstimate(Strict):
    """One body's estimate, on top of the global scales: its mass, its inertia, its lengths (its
    children's positions, centre of mass, sites and geoms: the link it carries) and an offset
    of its centre of mass (m, body frame)."""

    mass_scale: Pos = 1.0
    inertia_scale: Pos = 1.0
    length_scale: Pos = 1.0
    com_offset: Vec3 = [0.0, 0.0, 0.0]  # m, in the body frame


class ArmNominal(Strict):
    """The controller's model: the same MJCF with masses, inertias and lengths scaled, per
    ``bodies`` mass scales and centre-of-mass offsets, and the payload it believes held."""

    mass_scale: Pos = 1.0
    inertia_scale: Pos = 1.0
    length_scale: Pos = 1.0
    bodies: dict[str, BodyEstimate] = {}
    payload: Payload3Spec | None = None


class PathBase(Strict):
    manipulability_margin: NonNeg = 0.02  # m: the smallest singular value of J along the path


class Circle3Spec(PathBase):
    type: Literal["circle"]
    centre: Vec
    radius: Pos
    period: Pos
    normal: Vec3 = [0.0, 0.0, 1.0]
    phase: Finite = 0.0


class FigureEight3Spec(PathBase):
    type: Literal["figure_eight"]
    centre: Vec
    amplitude: Annotated[list[Pos], Field(min_length=2, max_length=2)]
    period: Pos
    normal: Vec3 = [0.0, 0.0, 1.0]


class MinimumJerk3Spec(PathBase):
    type: Literal["minimum_jerk"]
    start: Vec
    goal: Vec
    move_time: Pos
    t0: NonNeg = 0.0


class Hold3Spec(PathBase):
    type: Literal["hold"]
    point: Vec


PathSpec = Annotated[Circle3Spec | FigureEight3Spec | MinimumJerk3Spec | Hold3Spec,
                     Field(discriminator="type")]


class ArmInitial(Strict):
    """Initial joint angles ``q`` (rad; the posture; default all zero), and the tool moved to
    X_d(0) + ``tip_offset`` (m) by inverse kinematics from there (default: q as given, or on
    the path when q is not given); velocities ``qd``."""

    q: list[Finite] | None = None
    qd: list[Finite] | None = None
    tip_offset: Vec | None = None


class ArmSine(Strict):
    type: Literal["sine"]
    amplitude: Vec
    omega: Finite = 1.0
    phase: Finite = 0.0


class ArmConstant(Strict):
    type: Literal["constant"]
    value: Vec


class ArmStep(Strict):
    type: Literal["step"]
    value: Vec
    t0: NonNeg


class ArmNoiseDisturbance(Strict):
    type: Literal["noise"]
    sigma: Annotated[list[NonNeg], Field(min_length=2, max_length=3)]


ArmDisturbance = Annotated[ArmSine | ArmConstant | ArmStep | ArmNoiseDisturbance,
                           Field(discriminator="type")]


class ArmNoise(Strict):
    """Standard deviations of Gaussian measurement noise, drawn from the scenario seed: the
    tool point (m) and its velocity (m/s) on every task axis, the joint angles (rad) and
    velocities (rad/s) on every joint. The controller sees them; the log keeps the truth."""

    tip_position: NonNeg = 0.0
    tip_velocity: NonNeg = 0.0
    joint_position: NonNeg = 0.0
    joint_velocity: NonNeg = 0.0
    quantization: Quantization = Quantization()


class ArmScenario(Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    duration: Annotated[float, Field(gt=0, le=3600, allow_inf_nan=False)] = 4.0
    dt: Annotated[float, Field(gt=0, le=0.01, allow_inf_nan=False)] = 0.0005
    plant: ArmPlantSpec
    nominal: ArmNominal = ArmNominal()
    controller: SerializeAsAny[LawSpec]
    trajectory: PathSpec
    initial: ArmInitial = ArmInitial()
    disturbance: list[ArmDisturbance] = []
    noise: ArmNoise = ArmNoise()
    seed: Annotated[int, Field(ge=0)] = 0
    log: Log = Log()
    max_error: Pos = 0.5

    @model_validator(mode="after")
    def _consistent(self) -> ArmScenario:
        for i, ev in enumerate(self.plant.events):
            if ev.t > self.duration:
                raise ValueError(f"plant.events.{i}.t: {ev.t:g} s is after the end of the run "
                                 f"({self.duration:g} s)")
        return self


def is_arm_scenario(raw: Any) -> bool:
    """Does a parsed scenario name an arm other than the paper's?"""
    plant = raw.get("plant") if isinstance(raw, dict) else None
    return isinstance(plant, dict) and "arm" in plant and plant["arm"] != "two_link_elbow"


def arm_scenario_model(law: type[TaskSpaceController]) -> type[ArmScenario]:
    """The arm scenario schema with ``controller`` validated by ``law.Spec``."""
    return law_model(ArmScenario, law)


def arm_law_of(scn: ArmScenario) -> type[TaskSpaceController]:
    """The law a validated arm scenario was validated with: building it never resolves (nor
    imports) ``controller.type`` a second time."""
    law = validated_law(scn)
    return law if law is not None else resolve_law(scn.controller.type)


def validate_arm_scenario(raw: dict[str, Any], *, imports: Imports = False) -> ArmScenario:
    """Validate an arm scenario: the law that ``controller.type`` names (built-in, registered
    or ``package.module:Class``) gives the schema of ``controller``; an import path is
    imported only when ``imports`` allows it.

    Raises pydantic's ``ValidationError``, or ``afsmc.control.registry.UnknownLaw``."""
    ctrl = raw.get("controller")
    if isinstance(ctrl, dict) and isinstance(ctrl.get("type"), str):
        law = resolve_law(ctrl["type"], imports=imports)
        return arm_scenario_model(law).model_validate(raw)
    return ArmScenario.model_validate(raw)


AnyScenario = Scenario | ArmScenario


def paper_arm_only(scn: AnyScenario, what: str) -> Scenario:
    """``scn`` if it is the paper arm's; else a ``UserError`` saying ``what`` runs only there."""
    if isinstance(scn, ArmScenario):
        from afsmc.errors import UserError

        raise UserError(f"{scn.name}: plant.arm: {what} runs on the paper's two-link arm only "
                        "(an arm from an MJCF: afsmc run, validate, sweep and study --arm)")
    return scn


def validate_any(raw: dict[str, Any], *, imports: Imports = False) -> AnyScenario:
    """The paper arm's ``Scenario``, or an ``ArmScenario`` when ``plant.arm`` names another
    arm; ``plant.arm: two_link_elbow`` is the paper's arm (the key is dropped, so its runs and
    logs stay those of today). ``imports``: as ``validate_scenario``, for either arm."""
    if is_arm_scenario(raw):
        return validate_arm_scenario(raw, imports=imports)
    plant = raw.get("plant")
    if isinstance(plant, dict) and "arm" in plant:
        raw = {**raw, "plant": {k: v for k, v in plant.items() if k != "arm"}}
    return validate_scenario(raw, imports=imports)
