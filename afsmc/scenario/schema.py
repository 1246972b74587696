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

from pydantic import (
    BaseModel,
    Discriminator,
    Field,
    SerializeAsAny,
    Tag,
    create_model,
    field_validator,
    model_validator,
)

from afsmc.control.base import TaskSpaceController
from afsmc.control.registry import Imports, resolve_law
from afsmc.control.spec import LawSpec, NonNeg, Pos, Strict, param
from afsmc.scenario.motion import (
    CircleSpec,
    DisturbanceSpec,
    Initial,
    SineSpec,
    TrajectorySpec,
    Vec,
    Vec3,
)

__all__ = ["Scenario", "law_model", "law_of", "scenario_model", "validate_scenario",
           "validated_law"]

PerJoint = NonNeg | list[NonNeg]  # one number for every joint, or n


# ------------------------------------------------------------------ arm and plant
class ArmFile(Strict):
    """An MJCF file: its ``tool`` (site or body) and optionally the driven ``joints``."""

    mjcf: str = param(..., "", "the MJCF file (a path relative to the folder afsmc runs in)")
    tool: str = param(..., "", "a site or a body (its origin) of the model: the task-space point")
    joints: list[str] | None = param(None, "", "the driven joints, base first (default: every "
                                     "joint from the base to the tool)")


class PayloadSpec(Strict):
    """A grasped object: a point mass ``mass`` (kg) at ``offset`` (m) from the grasp point, in
    the grasp frame (the paper arm's link-2 tip [along the link, across it]; an MJCF arm's tool
    frame [x, y, z]); default: at the grasp point."""

    mass: NonNeg = param(..., "kg", "the payload's point mass")
    offset: Vec | None = param(None, "m", "from the grasp point, in the grasp frame: [along, "
                               "across link 2] on the paper's arm, [x, y, z] of the tool frame "
                               "on another (default: at the grasp point)")
    size: Annotated[list[Pos], Field(min_length=3, max_length=3)] | None = param(
        None, "m", "an MJCF arm's: a solid box of these edges along the tool frame's x, y, z "
        "(its inertia m (b^2 + c^2) / 12, ...), centred at the offset (default: a point mass)")


class Event(Strict):
    """At time ``t`` (s): ``grasp`` a payload, or ``release: true``. ``update_nominal``: the
    controller's model learns of it too (default false: only the plant changes)."""

    t: NonNeg = param(..., "s", "when the event happens")
    grasp: PayloadSpec | None = param(None, "", "the payload grasped at t")
    release: bool = param(False, "", "true: the payload held is released at t")
    update_nominal: bool = param(False, "", "the controller's model learns of the event too "
                                 "(false: only the plant changes)")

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

    arm: str | ArmFile = param("two_link_elbow", "", "the arm: two_link_elbow (the paper's), "
                               "a shipped arm (three_link, puma560, ur5e) or {mjcf, tool, joints}")
    L1: Pos | None = param(None, "m", "paper arm: length of link 1")
    L2: Pos | None = param(None, "m", "paper arm: length of link 2")
    m1: Pos | None = param(None, "kg", "paper arm: point mass at the end of link 1")
    m2: Pos | None = param(None, "kg", "paper arm: point mass at the end of link 2")
    g: Pos | None = param(None, "m/s^2", "paper arm: gravity")
    links: Literal["point", "rod"] | None = param(
        None, "", "paper arm: point (the paper's masses at the link ends) or rod (uniform rods: "
        "mass at L/2, inertia m L^2/12 about it)")
    backend: Literal["mujoco", "analytic"] = param(
        "mujoco", "", "paper arm: mujoco, or analytic (its closed forms integrated)")
    substeps: Annotated[int, Field(ge=1, le=1000)] = param(1, "", "physics steps per control "
                                                           "period")
    torque_limit: Pos | list[Pos] | None = param(None, "N m", "the applied torques are clipped "
                                                 "to +-limit: one number or one per joint")
    payload: PayloadSpec | None = param(None, "", "a payload held from t = 0")
    events: list[Event] = param([], "", "grasps and releases during the run")
    joint_damping: PerJoint = param(0.0, "N m s/rad", "viscous joint damping, added to the "
                                    "model's; the controller's model lacks it (one or n numbers)")
    joint_friction: PerJoint = param(0.0, "N m", "MuJoCo's joint friction loss, a constraint "
                                     "(the analytic backend refuses it; one or n numbers)")
    armature: PerJoint = param(0.0, "kg m^2", "rotor inertia, added to the model's; the "
                               "controller's model lacks it (one or n numbers)")
    control_delay: Annotated[int, Field(ge=0, le=1000)] = param(
        0, "control periods", "between computing a torque and applying it (zero torque until "
        "the first command arrives)")


class BodyEstimate(Strict):
    """One body's estimate, on top of the global scales: its mass, its inertia, its lengths (its
    children's positions, centre of mass, sites and geoms: the link it carries) and an offset
    of its centre of mass (m, body frame)."""

    mass_scale: Pos = param(1.0, "", "factor on the body's mass")
    inertia_scale: Pos = param(1.0, "", "factor on the body's rotational inertia (on top of "
                               "its mass scale)")
    length_scale: Pos = param(1.0, "", "factor on the positions measured in the body's frame "
                              "(the link it carries)")
    com_offset: Vec3 = param([0.0, 0.0, 0.0], "m", "shift of the centre of mass, body frame")


class NominalSpec(Strict):
    """The controller's model: the arm's with masses, inertias and lengths scaled (globally
    and per body in ``bodies``), centres of mass moved, and the payload it believes held. The
    paper arm's own keys: its estimates ``L1``, ``L2``, ``m1``, ``m2``, ``g`` (Table 1, right
    column; L2_hat printed "0.9 kg" is 0.9 m), which the scales multiply."""

    L1: Pos | None = param(None, "m", "paper arm: the controller's estimate of L1")
    L2: Pos | None = param(None, "m", "paper arm: the controller's estimate of L2")
    m1: Pos | None = param(None, "kg", "paper arm: the controller's estimate of m1")
    m2: Pos | None = param(None, "kg", "paper arm: the controller's estimate of m2")
    g: Pos | None = param(None, "m/s^2", "paper arm: the controller's estimate of g")
    mass_scale: Pos = param(1.0, "", "factor on every mass of the controller's model")
    inertia_scale: Pos = param(1.0, "", "factor on every rotational inertia, on top of the mass "
                               "scale (not on the paper's arm: point masses)")
    length_scale: Pos = param(1.0, "", "factor on every length (J_hat is wrong, as in the "
                              "paper)")
    bodies: dict[str, BodyEstimate] = param({}, "", "per body estimates by body name, on top "
                                            "of the global scales")
    payload: PayloadSpec | None = param(None, "", "the payload the controller believes held")


class Quantization(Strict):
    """Resolution of the position measurements (0 = none): encoder steps of the joint angles
    (rad) and of the tip sensor (m). Applied after the noise."""

    joint_position: NonNeg = param(0.0, "rad", "the encoder step of the joint angles")
    tip_position: NonNeg = param(0.0, "m", "the resolution of the tip sensor")


class Noise(Strict):
    """Standard deviations of Gaussian measurement noise, drawn from the scenario seed, and
    the measurement's ``quantization``."""

    tip_position: NonNeg = param(0.0, "m", "σ of the measured tool point")
    tip_velocity: NonNeg = param(0.0, "m/s", "σ of the measured tool velocity")
    joint_position: NonNeg = param(0.0, "rad", "σ of the measured joint angles")
    joint_velocity: NonNeg = param(0.0, "rad/s", "σ of the measured joint velocities")
    quantization: Quantization = param(Quantization(), "", "the measurement's resolution")


class Log(Strict):
    """MCAP logging: one data message every ``every`` control steps; /tf, /scene at
    ``viewer_rate`` Hz; ``path`` (default logs/<name>.mcap)."""

    every: Annotated[int, Field(ge=1)] = param(1, "control steps", "one data message every "
                                               "`every` control steps")
    viewer_rate: Annotated[float, Field(gt=0, le=1000)] = param(50.0, "Hz", "the rate of /tf "
                                                                "and /scene")
    path: str | None = param(None, "", "the log file (default logs/<name>.mcap)")


def _task_tag(value: Any) -> str:
    """Which form ``task`` is given in: a name, or a partial task's mapping."""
    return "named_task" if isinstance(value, str) else "partial_task"


class PointingTask(Strict):
    """The partial task: the tool point (``position: true``) and the direction of the tool-frame
    ``axis`` (a unit vector is not needed: it is normalised), its roll about it left free:
    m = 5 (x, y, z, then the turn across the axis, ru and rv, rad)."""

    position: Literal[True] = param(True, "", "the tool point is tracked (always true)")
    axis: Vec3 = param(..., "", "the pointed axis, in the tool frame")

    @field_validator("axis")
    @classmethod
    def _nonzero(cls, axis: list[float]) -> list[float]:
        if not any(axis):
            raise ValueError("must not be zero")
        return axis


class Scenario(Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")] = param(
        ..., "", "the run's name (letters, digits, _ . -): the default log is logs/<name>.mcap")
    description: str = param("", "", "free text")
    duration: Annotated[float, Field(gt=0, le=3600, allow_inf_nan=False)] = param(
        10.0, "s", "the length of the run")
    dt: Annotated[float, Field(gt=0, le=0.01, allow_inf_nan=False)] = param(
        0.0005, "s", "the control period (and the physics step, times plant.substeps)")
    plant: PlantSpec = param(PlantSpec(), "", "the true arm and how it is simulated")
    nominal: NominalSpec = param(NominalSpec(), "", "the controller's (mis-estimated) model")
    # the law's own Spec: see validate_scenario
    controller: SerializeAsAny[LawSpec] = param(..., "", "the law (type) and its parameters")
    trajectory: TrajectorySpec = param(CircleSpec(type="circle"), "", "the desired path")
    initial: Initial = param(Initial(), "", "the initial state")
    disturbance: list[DisturbanceSpec] = param([SineSpec(type="sine")], "", "external forces "
                                               "at the tool, summed")
    noise: Noise = param(Noise(), "", "measurement noise and quantization")
    seed: Annotated[int, Field(ge=0)] = param(0, "", "the one seed of every random draw")
    log: Log = param(Log(), "", "MCAP logging")
    max_error: Pos = param(0.5, "m", "a larger tracking error ends the run as diverged")
    task: Annotated[Annotated[Literal["position", "pose"], Tag("named_task")]
                    | Annotated[PointingTask, Tag("partial_task")],
                    Discriminator(_task_tag)] = param(
        "position", "", "position: the tool point (m = 2 or 3); pose: the point and the tool's "
        "orientation (m = 6); {position: true, axis}: the point and a pointed axis (m = 5)")

    @property
    def task_kind(self) -> str:
        """"position", "pose" or "pointing" (``task: {position: true, axis: [...]}``)."""
        return self.task if isinstance(self.task, str) else "pointing"

    @property
    def task_axis(self) -> tuple[float, float, float] | None:
        """The pointed tool-frame axis of the partial task, else None."""
        return None if isinstance(self.task, str) else tuple(self.task.axis)  # type: ignore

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
        if (self.task != "position") != (self.trajectory.orientation is not None):
            raise ValueError("trajectory.orientation: give it with task: pose or a pointed "
                             "axis, and only then" if self.task == "position" else
                             "task: a pose or a pointed axis needs trajectory.orientation "
                             "(fixed, slerp, turn or look_at)")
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
