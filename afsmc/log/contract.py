"""The MCAP log contract: topic names, schema names and the JSON Schemas of the JSON topics.

One source for these facts; the writer, the reader, the Foxglove layout and the tests use them.
log_time of every message is the simulation time in nanoseconds.

| topic           | encoding | schema                   | rate                |
|-----------------|----------|--------------------------|---------------------|
| /joint_states   | protobuf | foxglove.JointStates     | every control step  |
| /task           | json     | afsmc.Task               | every control step  |
| /control        | json     | afsmc.Control            | every control step  |
| /adaptation     | json     | afsmc.Adaptation         | every control step  |
| /disturbance    | json     | afsmc.Disturbance        | every control step  |
| /tf             | protobuf | foxglove.FrameTransforms | viewer rate (50 Hz) |
| /scene          | protobuf | foxglove.SceneUpdate     | viewer rate (50 Hz) |
| /events         | protobuf | foxglove.Log             | when they happen    |

"every control step" is thinned to every ``log.every``-th step when the scenario asks.
Metadata records ``afsmc.run``, ``afsmc.metrics`` and ``afsmc.events``; attachments
``scenario.yaml`` (the resolved scenario) and ``model.xml`` (the MuJoCo model as compiled
for the run).
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "ATTACHMENT_MODEL",
    "ATTACHMENT_SCENARIO",
    "DATA_TOPICS",
    "FRAMES",
    "JOINT_NAMES",
    "METADATA_METRICS",
    "METADATA_RUN",
    "TOPICS",
    "adaptation_schema",
    "control_schema",
    "disturbance_schema",
    "task_schema",
]

JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE = (
    "/joint_states", "/task", "/control", "/adaptation", "/disturbance")
TF, SCENE, EVENTS = "/tf", "/scene", "/events"
TOPICS = (JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE, TF, SCENE, EVENTS)
DATA_TOPICS = (JOINT_STATES, TASK, CONTROL, ADAPTATION, DISTURBANCE)
JOINT_NAMES = ("q1", "q2")
FRAMES = ("world", "link1", "link2", "tip", "tool")

METADATA_RUN = "afsmc.run"
METADATA_METRICS = "afsmc.metrics"
METADATA_EVENTS = "afsmc.events"  # the event list as JSON, with each grasp's mass and offset

ATTACHMENT_SCENARIO = "scenario.yaml"
ATTACHMENT_MODEL = "model.xml"

_VEC2 = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_T = {"type": "number", "description": "simulation time (s)"}


def _object(title: str, description: str, props: dict[str, Any]) -> dict[str, Any]:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "description": description,
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
    }


def _vec(description: str) -> dict[str, Any]:
    return {**_VEC2, "description": description}


def task_schema() -> dict[str, Any]:
    return _object("afsmc.Task", "Task-space state of the tool point, each [x, y] in SI units", {
        "t": _T,
        "x": _vec("measured point position, true (m)"),
        "x_des": _vec("desired position X_d (m)"),
        "xd": _vec("measured point velocity, true (m/s)"),
        "xd_des": _vec("desired velocity (m/s)"),
        "e": _vec("tracking error x - x_des (m)"),
        "s": _vec("sliding variable edot + lambda e (m/s)"),
    })


def control_schema(term_names: tuple[str, ...]) -> dict[str, Any]:
    props = {
        "t": _T,
        "F": _vec("task-space force of the law (N)"),
        "tau": _vec("joint torque as applied, after limits (N m)"),
    }
    for name in term_names:
        props[name] = _vec(f"law term {name} (N)")
    return _object("afsmc.Control", "Control law output and its named terms", props)


def adaptation_schema(labels: tuple[str, ...]) -> dict[str, Any]:
    state = {
        "type": "object",
        "description": "adaptive state used at this step, by label",
        "properties": {label: {"type": "number"} for label in labels},
        "required": list(labels),
        "additionalProperties": False,
    }
    return _object("afsmc.Adaptation", "The controller's adaptive state", {"t": _T,
                                                                          "state": state})


def disturbance_schema() -> dict[str, Any]:
    return _object("afsmc.Disturbance", "External disturbance acting on the plant", {
        "t": _T,
        "F_ext": _vec("task-space force at the tool point, -T_dX (N)"),
        "tau_ext": _vec("its generalized joint force J^T F_ext as added to the plant (N m)"),
    })
