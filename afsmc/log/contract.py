"""The MCAP log contract: topic names, schema names, fields with units, and their protobuf schemas.

One source for these facts; the encoder, the reader, the layouts and the tests use them.
log_time of every message is the simulation time in nanoseconds. Every topic is protobuf; the
schema of each is a FileDescriptorSet stored in the file (Foxglove and the MCAP readers decode
with it).

| topic           | schema                   | rate                |
|-----------------|--------------------------|---------------------|
| /joint_states   | foxglove.JointStates     | every control step  |
| /task           | afsmc.Task               | every control step  |
| /control        | afsmc.Control            | every control step  |
| /adaptation     | afsmc.Adaptation         | every control step  |
| /disturbance    | afsmc.Disturbance        | every control step  |
| /tf             | foxglove.FrameTransforms | viewer rate (50 Hz) |
| /scene          | foxglove.SceneUpdate     | viewer rate (50 Hz) |
| /events         | foxglove.Log             | when they happen    |

"every control step" is thinned to every ``log.every``-th step when the scenario asks.
The afsmc messages were JSON until the log had to cost less than the physics step: their
protobuf bytes are encoded for all rows at once (``afsmc.log.rows``), their message paths in
Foxglove (``/task.e[0]``, ``/adaptation.state.eta_x_NB``) are unchanged.
Metadata records ``afsmc.run``, ``afsmc.metrics`` and ``afsmc.events``; attachments
``scenario.yaml`` (the resolved scenario) and ``model.xml`` (the MuJoCo model as compiled
for the run).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from google.protobuf import descriptor_pb2 as pb

__all__ = [
    "ATTACHMENT_MODEL",
    "ATTACHMENT_SCENARIO",
    "DATA_TOPICS",
    "JOINT_NAMES",
    "METADATA_METRICS",
    "METADATA_RUN",
    "PAYLOAD_ENTITY",
    "TARGET_FRAME",
    "TOOL_FRAME",
    "TOOL_LABEL",
    "TOPICS",
    "WORLD_FRAME",
    "Field",
    "adaptation_fields",
    "control_fields",
    "descriptor_set",
    "disturbance_fields",
    "task_fields",
]

JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE = (
    "/joint_states", "/task", "/control", "/adaptation", "/disturbance")
TF, SCENE, EVENTS = "/tf", "/scene", "/events"
TOPICS = (JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE, TF, SCENE, EVENTS)
DATA_TOPICS = (JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE)
AFSMC_TOPICS = (TASK, CONTROL, ADAPTATION, DISTURBANCE)
SCHEMA_NAMES = {
    JOINT_STATES: "foxglove.JointStates", TASK: "afsmc.Task", CONTROL: "afsmc.Control",
    ADAPTATION: "afsmc.Adaptation", DISTURBANCE: "afsmc.Disturbance",
    TF: "foxglove.FrameTransforms", SCENE: "foxglove.SceneUpdate", EVENTS: "foxglove.Log"}
JOINT_NAMES = ("q1", "q2")
#: /tf: the arm's body tree, frame ids the body names, under ``WORLD_FRAME`` (the paper's arm:
#: world -> link1 -> link2 -> payload)
WORLD_FRAME = "world"
#: /tf on a pose or pointing task: the measured tool frame and the target frame (x_d, R_d),
#: each a child of ``WORLD_FRAME``, drawn by the 3D panel as axes
TOOL_FRAME, TARGET_FRAME = "tool_frame", "target_frame"
#: /scene: the entity of the held payload and the tool point (label ``TOOL_LABEL``), locked to
#: the frame of the body that holds the grasp, deleted at a release
PAYLOAD_ENTITY, TOOL_LABEL = "payload", "tool"

METADATA_RUN = "afsmc.run"
METADATA_METRICS = "afsmc.metrics"
METADATA_EVENTS = "afsmc.events"  # the event list as JSON, with each grasp's mass and offset

ATTACHMENT_SCENARIO = "scenario.yaml"
ATTACHMENT_MODEL = "model.xml"

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Field:
    """One field of an afsmc message: ``size`` 0 is a double, 2 an [x, y] (or joint 1, 2)
    pair; ``unit`` and ``meaning`` are for people (layouts, docs). Field numbers follow the
    order of the message's field list, from 1."""

    name: str
    size: int
    unit: str
    meaning: str


def _checked(names: tuple[str, ...], what: str) -> tuple[str, ...]:
    for name in names:
        if not _IDENTIFIER.match(name):
            raise ValueError(f"{what} {name!r} is not an identifier (letters, digits, _)")
    return names


_T = Field("t", 0, "s", "simulation time")


def task_fields() -> tuple[Field, ...]:
    """afsmc.Task: the task-space state of the measured (tool) point; on a pose or pointing
    task x, e and s hold the orientation's coordinates after the point's (rad, rad/s), and
    the orientations themselves are given as quaternions."""
    return (_T,
            Field("x", 2, "m", "measured point position, true"),
            Field("x_des", 2, "m", "desired position X_d"),
            Field("xd", 2, "m/s", "measured point velocity, true"),
            Field("xd_des", 2, "m/s", "desired velocity"),
            Field("e", 2, "m", "tracking error x - x_des"),
            Field("s", 2, "m/s", "sliding variable edot + lambda e"),
            Field("orientation", 2, "", "measured tool orientation, quaternion (w, x, y, z), "
                  "world; a pose or pointing task only (else empty)"),
            Field("orientation_des", 2, "", "desired tool orientation R_d, quaternion "
                  "(w, x, y, z), world; a pose or pointing task only"))


def control_fields(term_names: tuple[str, ...]) -> tuple[Field, ...]:
    """afsmc.Control: the law's task-space force, the applied torque and the law's terms."""
    own = (_T, Field("F", 2, "N", "task-space force of the law"),
           Field("tau", 2, "N m", "joint torque as applied, after limits"))
    clash = set(_checked(term_names, "control term")) & {f.name for f in own}
    if clash:
        raise ValueError(f"control term {sorted(clash)[0]!r} clashes with a field of /control")
    return own + tuple(Field(name, 2, "N", f"law term {name}") for name in term_names)


def adaptation_fields(labels: tuple[str, ...]) -> tuple[Field, ...]:
    """afsmc.Adaptation: ``t`` and the nested ``state`` (afsmc.Adaptation.State), one double
    per label of the controller's adaptive state (unit: the law's own)."""
    return (_T, *(Field(label, 0, "", "adaptive state") for label in
                  _checked(labels, "adaptive state label")))


def disturbance_fields() -> tuple[Field, ...]:
    """afsmc.Disturbance: the external disturbance acting on the plant."""
    return (_T, Field("F_ext", 2, "N", "task-space force at the tool point, -T_dX"),
            Field("tau_ext", 2, "N m", "its generalized joint force J^T F_ext, as applied"))


def _message(proto: pb.DescriptorProto, fields: tuple[Field, ...]) -> None:
    for number, f in enumerate(fields, start=1):
        proto.field.add(
            name=f.name, number=number, type=pb.FieldDescriptorProto.TYPE_DOUBLE,
            label=(pb.FieldDescriptorProto.LABEL_REPEATED if f.size
                   else pb.FieldDescriptorProto.LABEL_OPTIONAL))


def descriptor_set(topic: str, *, term_names: tuple[str, ...] = (),
                   labels: tuple[str, ...] = ()) -> bytes:
    """The serialized FileDescriptorSet (proto3) of an afsmc topic's message."""
    name = SCHEMA_NAMES[topic].split(".", 1)[1]
    file = pb.FileDescriptorProto(name=f"afsmc/{name}.proto", package="afsmc", syntax="proto3")
    msg = file.message_type.add(name=name)
    if topic == TASK:
        _message(msg, task_fields())
    elif topic == CONTROL:
        _message(msg, control_fields(term_names))
    elif topic == DISTURBANCE:
        _message(msg, disturbance_fields())
    elif topic == ADAPTATION:
        t, *state = adaptation_fields(labels)
        _message(msg, (t,))
        _message(msg.nested_type.add(name="State"), tuple(state))
        msg.field.add(name="state", number=2, type=pb.FieldDescriptorProto.TYPE_MESSAGE,
                      label=pb.FieldDescriptorProto.LABEL_OPTIONAL,
                      type_name=".afsmc.Adaptation.State")
    else:
        raise KeyError(topic)
    return pb.FileDescriptorSet(file=[file]).SerializeToString()
