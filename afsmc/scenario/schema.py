"""The scenario file schema: every key, its unit, its default, validated before anything runs.

A scenario is YAML with the top-level keys ``name``, ``description``, ``duration``, ``dt``,
``plant``, ``nominal``, ``controller``, ``trajectory``, ``initial``, ``disturbance``, ``noise``,
``seed``, ``log``. Unknown keys are errors. Defaults are the paper's values where it gives them
(Table 1, Table 2, T_dX = 5 sin t). Reading files and ``--set`` overrides: ``scenario_file``.
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, Field, SerializeAsAny, create_model, model_validator

from afsmc.control.base import TaskSpaceController
from afsmc.control.registry import Imports, resolve_law
from afsmc.control.spec import (
    Finite,
    LawSpec,
    NonNeg,
    NonNegPair,
    Pair,
    Pos,
    PosPair,
    Strict,
    paper_defaults,
)

__all__ = ["Scenario", "law_model", "law_of", "scenario_model", "validate_scenario",
           "validated_law"]

# ------------------------------------------------------------------ arm and plant
class Arm(Strict):
    """Link lengths L1, L2 (m), point masses m1, m2 (kg), gravity g (m/s^2)."""

    L1: Pos
    L2: Pos
    m1: Pos
    m2: Pos
    g: Pos = 9.8


class PayloadSpec(Strict):
    """A grasped object: point mass ``mass`` (kg) at the contact point, ``offset`` (m) from
    the link-2 tip in the link-2 frame [along the link, across it]."""

    mass: NonNeg
    offset: Pair = [0.0, 0.0]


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


class TwoLinkPlantSpec(Arm):
    """The true arm (Table 1, left column) and how it is simulated."""

    L1: Pos = 1.0
    L2: Pos = 0.8
    m1: Pos = 5.0
    m2: Pos = 4.0
    backend: Literal["mujoco", "analytic"] = "mujoco"
    substeps: Annotated[int, Field(ge=1, le=1000)] = 1
    torque_limit: PosPair | None = None  # N m per joint
    payload: PayloadSpec | None = None  # held from t = 0
    events: list[Event] = []
    # effects beyond eq. (1) (the controllers' model never contains them)
    joint_damping: NonNegPair = [0.0, 0.0]  # N m s/rad per joint, viscous
    joint_friction: NonNegPair = [0.0, 0.0]  # N m per joint, MuJoCo frictionloss
    armature: NonNegPair = [0.0, 0.0]  # kg m^2 per joint, rotor inertia
    links: Literal["point", "rod"] = "point"  # rod: mass at L/2, inertia m L^2/12 about it
    control_delay: Annotated[int, Field(ge=0, le=1000)] = 0  # whole control periods


class Nominal(Arm):
    """The controller's estimates (Table 1, right column; L2_hat printed "0.9 kg" is 0.9 m)."""

    L1: Pos = 1.1
    L2: Pos = 0.9
    m1: Pos = 4.5
    m2: Pos = 3.5
    payload: PayloadSpec | None = None  # a payload the controller believes it holds


# ------------------------------------------------------------ trajectory, initial, disturbance
class TrajectoryBase(Strict):
    singularity_margin: Annotated[float, Field(gt=0, lt=1)] = 0.2  # min |sin q2| on the path


class CircleSpec(TrajectoryBase):
    type: Literal["circle"]
    centre: Pair = [1.0, 0.5]  # m
    radius: Pos = 0.3  # m
    period: Pos = 6.283185307179586  # s
    phase: Finite = 0.0  # rad


class FigureEightSpec(TrajectoryBase):
    type: Literal["figure_eight"]
    centre: Pair = [1.0, 0.5]
    amplitude: PosPair = [0.3, 0.15]
    period: Pos = 8.0


class MinimumJerkSpec(TrajectoryBase):
    type: Literal["minimum_jerk"]
    start: Pair
    goal: Pair
    move_time: Pos  # s
    t0: NonNeg = 0.0


class HoldSpec(TrajectoryBase):
    type: Literal["hold"]
    point: Pair


TrajectorySpec = Annotated[
    CircleSpec | FigureEightSpec | MinimumJerkSpec | HoldSpec, Field(discriminator="type")
]


class Initial(Strict):
    """Initial state: joint angles ``q`` (rad), or the tip placed at X_d(0) + ``tip_offset`` (m)
    by inverse kinematics on the true arm with sign(sin q2) = ``elbow``; velocities ``qd``."""

    q: Pair | None = None
    tip_offset: Pair = [0.02, -0.02]
    elbow: Literal[1, -1] = 1
    qd: Pair = [0.0, 0.0]


class SineSpec(Strict):
    type: Literal["sine"]
    amplitude: Pair = [5.0, 5.0]  # N
    omega: Finite = 1.0  # rad/s
    phase: Finite = 0.0


class StepSpec(Strict):
    type: Literal["step"]
    value: Pair
    t0: NonNeg


class ConstantSpec(Strict):
    type: Literal["constant"]
    value: Pair


class NoiseDisturbanceSpec(Strict):
    type: Literal["noise"]
    sigma: NonNegPair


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
    plant: TwoLinkPlantSpec = TwoLinkPlantSpec()
    nominal: Nominal = Nominal()
    controller: SerializeAsAny[LawSpec]  # the law's own Spec: see validate_scenario
    trajectory: TrajectorySpec = CircleSpec(type="circle")
    initial: Initial = Initial()
    disturbance: list[DisturbanceSpec] = [SineSpec(type="sine")]
    noise: Noise = Noise()
    seed: Annotated[int, Field(ge=0)] = 0
    log: Log = Log()
    max_error: Pos = 0.5  # m: a larger tracking error ends the run as diverged

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        steps = self.duration / self.dt
        if steps > 2e7:
            raise ValueError(f"duration/dt = {steps:.3g} steps is more than 2e7")
        for i, ev in enumerate(self.plant.events):
            if ev.t > self.duration:
                raise ValueError(
                    f"plant.events.{i}.t: {ev.t:g} s is after the end of the run "
                    f"({self.duration:g} s)"
                )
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


def scenario_model(law: type[TaskSpaceController]) -> type[Scenario]:
    """The paper arm's scenario schema with ``controller`` validated by ``law.Spec`` with
    its paper defaults (Table 2)."""
    return law_model(Scenario, law, paper_defaults(law.Spec))


def law_of(scn: Scenario) -> type[TaskSpaceController]:
    """The law a validated scenario was validated with: building it never resolves (nor
    imports) ``controller.type`` a second time."""
    law = validated_law(scn)
    return law if law is not None else resolve_law(scn.controller.type)


def validate_scenario(raw: dict[str, Any], *, imports: Imports = False) -> Scenario:
    """Validate a parsed scenario: the law that ``controller.type`` names (built-in, registered
    or ``package.module:Class``) gives the schema of the ``controller`` section. An import path
    is imported only when ``imports`` allows it (``afsmc.control.registry``).

    Raises pydantic's ``ValidationError``, or ``afsmc.control.registry.UnknownLaw``.
    """
    ctrl = raw.get("controller")
    if isinstance(ctrl, dict) and isinstance(ctrl.get("type"), str):
        return scenario_model(resolve_law(ctrl["type"], imports=imports)).model_validate(raw)
    return Scenario.model_validate(raw)  # no law named: the schema says what is missing
