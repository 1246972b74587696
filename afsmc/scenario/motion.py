"""The scenario's motion sections: the desired path (with the tool's orientation on a pose
or pointing task), the start, and the external disturbance at the tool (part of the schema,
``afsmc.scenario.schema``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from afsmc.control.spec import Finite, NonNeg, Pos, Strict, param

Vec = Annotated[list[Finite], Field(min_length=2, max_length=3)]  # m numbers, m = 2 or 3
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
#: a force on every task axis: m numbers (a pose's: a force (N) and a torque (N m), m = 6)
TaskVec = Annotated[list[Finite], Field(min_length=2, max_length=6)]


class Rotation(Strict):
    """An orientation: ``rpy`` (degrees; R = Rz(yaw) Ry(pitch) Rx(roll)) or ``quaternion``
    (w, x, y, z)."""

    rpy: Vec3 | None = param(None, "deg", "roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)")
    quaternion: Annotated[list[Finite], Field(min_length=4, max_length=4)] | None = param(
        None, "", "w, x, y, z (normalised when read)")

    @model_validator(mode="after")
    def _one(self) -> Rotation:
        if (self.rpy is None) == (self.quaternion is None):
            raise ValueError("give exactly one of rpy: [roll, pitch, yaw] or quaternion: "
                             "[w, x, y, z]")
        if self.quaternion is not None and not any(self.quaternion):
            raise ValueError("quaternion: must not be zero")
        return self


class FixedOrientationSpec(Strict):
    type: Literal["fixed"] = param(..., "", "fixed: one orientation throughout")
    rotation: Rotation = param(..., "", "the orientation")


class SlerpSpec(Strict):
    type: Literal["slerp"] = param(..., "", "slerp: from start to goal about one axis")
    start: Rotation = param(..., "", "the orientation until t0")
    goal: Rotation = param(..., "", "the orientation from t0 + move_time on")
    move_time: Pos = param(..., "s", "duration of the move, on a minimum-jerk time law")
    t0: NonNeg = param(0.0, "s", "start of the move")


class TurnSpec(Strict):
    type: Literal["turn"] = param(..., "", "turn: at a constant rate about a world axis")
    start: Rotation = param(..., "", "the orientation at t = 0")
    axis: Vec3 = param(..., "", "the axis of the turn, world frame")
    rate: Finite = param(..., "rad/s", "the rate of the turn")


class LookAtSpec(Strict):
    type: Literal["look_at"] = param(..., "", "look_at: the tool's z axis points at a point")
    point: Vec3 = param(..., "m", "the world point the tool's z axis points at")
    up: Vec3 = param([0.0, 0.0, 1.0], "", "world direction: the tool's x axis as close to "
                     "up x z as the pointing allows")


OrientationSpec = Annotated[FixedOrientationSpec | SlerpSpec | TurnSpec | LookAtSpec,
                            Field(discriminator="type")]


class TrajectoryBase(Strict):
    """How close to a singular pose the path may come: the paper arm's ``singularity_margin``
    (min |sin q2|), an MJCF arm's ``manipulability_margin`` (m, the smallest singular value of
    J); each arm's default is its source's."""

    singularity_margin: Annotated[float, Field(gt=0, lt=1)] | None = param(
        None, "", "paper arm: the smallest |sin q2| allowed on the path")
    manipulability_margin: NonNeg | None = param(
        None, "m", "another arm: the smallest singular value of J allowed on the path")
    orientation: OrientationSpec | None = param(None, "", "the tool's orientation (with "
                                                "task: pose, and only then)")


class CircleSpec(TrajectoryBase):
    type: Literal["circle"] = param(..., "", "circle: at a constant speed")
    centre: Vec = param([1.0, 0.5], "m", "the centre (m numbers)")
    radius: Pos = param(0.3, "m", "the radius")
    period: Pos = param(6.283185307179586, "s", "the time of one turn")
    phase: Finite = param(0.0, "rad", "the angle on the circle at t = 0")
    normal: Vec3 = param([0.0, 0.0, 1.0], "", "the normal of the circle's plane (m = 3)")


class FigureEightSpec(TrajectoryBase):
    type: Literal["figure_eight"] = param(..., "", "figure_eight: a Lissajous figure 1:2")
    centre: Vec = param([1.0, 0.5], "m", "the centre (m numbers)")
    amplitude: Annotated[list[Pos], Field(min_length=2, max_length=2)] = param(
        [0.3, 0.15], "m", "the half widths [u, v] along the plane's two axes")
    period: Pos = param(8.0, "s", "the time of one figure")
    normal: Vec3 = param([0.0, 0.0, 1.0], "", "the normal of the figure's plane (m = 3)")


class MinimumJerkSpec(TrajectoryBase):
    type: Literal["minimum_jerk"] = param(..., "", "minimum_jerk: a move from start to goal, "
                                          "then rest")
    start: Vec = param(..., "m", "the point until t0")
    goal: Vec = param(..., "m", "the point from t0 + move_time on")
    move_time: Pos = param(..., "s", "the duration of the move")
    t0: NonNeg = param(0.0, "s", "the start of the move")


class HoldSpec(TrajectoryBase):
    type: Literal["hold"] = param(..., "", "hold: one point throughout")
    point: Vec = param(..., "m", "the point held")


TrajectorySpec = Annotated[
    CircleSpec | FigureEightSpec | MinimumJerkSpec | HoldSpec, Field(discriminator="type")
]


class Initial(Strict):
    """The initial state: joint angles ``q`` (rad; default all zero), then the tool moved to
    X_d(0) + ``tip_offset`` (m) by inverse kinematics from q; ``tip_offset`` defaults to the
    arm source's when q is not given (the paper arm's [0.02, -0.02]; else on the path). On the
    paper arm the inverse kinematics is its closed form with sign(sin q2) = ``elbow``, used
    only when q is not given. Velocities ``qd`` (rad/s, default 0)."""

    q: list[Finite] | None = param(None, "rad", "the joint angles (n numbers; default all "
                                   "zero)")
    tip_offset: Vec | None = param(None, "m", "the tool moved to X_d(0) + tip_offset by inverse "
                                   "kinematics from q")
    elbow: Literal[1, -1] | None = param(None, "", "paper arm: the sign of sin q2 of its "
                                         "closed-form inverse kinematics (used without q)")
    qd: list[Finite] | None = param(None, "rad/s", "the joint velocities (default 0)")


class SineSpec(Strict):
    type: Literal["sine"] = param(..., "", "sine: amplitude sin(omega t + phase) per axis")
    amplitude: TaskVec = param([5.0, 5.0], "N", "one per task axis (a pose's rotation axes: "
                               "N m)")
    omega: Finite = param(1.0, "rad/s", "the angular frequency")
    phase: Finite = param(0.0, "rad", "the phase at t = 0")


class StepSpec(Strict):
    type: Literal["step"] = param(..., "", "step: value from t0 on")
    value: TaskVec = param(..., "N", "one per task axis (a pose's rotation axes: N m)")
    t0: NonNeg = param(..., "s", "when the step comes")


class ConstantSpec(Strict):
    type: Literal["constant"] = param(..., "", "constant: value throughout")
    value: TaskVec = param(..., "N", "one per task axis (a pose's rotation axes: N m)")


class NoiseDisturbanceSpec(Strict):
    type: Literal["noise"] = param(..., "", "noise: Gaussian, drawn from the scenario seed")
    sigma: Annotated[list[NonNeg], Field(min_length=2, max_length=6)] = param(
        ..., "N", "the standard deviation per task axis (a pose's rotation axes: N m)")


DisturbanceSpec = Annotated[
    SineSpec | StepSpec | ConstantSpec | NoiseDisturbanceSpec, Field(discriminator="type")
]


