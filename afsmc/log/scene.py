"""The viewer topics: /tf and /scene at about the viewer rate, /events when they happen.

The arm is drawn in the world x-z plane (the task-space y is the world z). /tf is the arm's frame
tree, a chain as a robot's is: world -> link1 (at the shoulder, rotated about -y, the hinge axis
of the model, by q1) -> link2 (L1 along link1, rotated by q2) -> tip (L2 along link2); their
world poses are those of ``afsmc.arm.kinematics.link_points``. The tool point is no frame (a
viewer keeps a frame's last transform forever): the ``payload`` entity, locked to the tip frame
and deleted at a release, draws it with its label and the payload. The scene's constant
entities (the links, the desired path) are encoded once; each update appends its own entities
(the tip trail, the payload) to those bytes, which protobuf reads as one SceneUpdate.
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.arm.params import ArmParams, Payload
from afsmc.log import contract as S
from afsmc.sim.events import changes_from_records, payload_per_row
from afsmc.sim.result import RunResult
from foxglove import messages as fm

__all__ = ["event_messages", "viewer_messages"]

_LEVELS = {"info": fm.LogLevel.Info, "warning": fm.LogLevel.Warning, "error": fm.LogLevel.Error}
_IDENTITY = fm.Quaternion(w=1.0)
_TRAIL_S = 2.0  # the tip trail shows the last 2 s


def _ns(t: float) -> int:
    return round(t * 1e9)


def _stamp(t: float) -> fm.Timestamp:
    ns = _ns(t)
    return fm.Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def _about_minus_y(angle: float) -> fm.Quaternion:
    """Rotation by ``angle`` about -y: takes world x towards world z (task-space y)."""
    return fm.Quaternion(x=0.0, y=-math.sin(0.5 * angle), z=0.0, w=math.cos(0.5 * angle))


def _color(r: float, g: float, b: float, a: float = 1.0) -> fm.Color:
    return fm.Color(r=r, g=g, b=b, a=a)


def _link_entity(name: str, length: float, mass_radius: float, color: fm.Color) -> fm.SceneEntity:
    along_x = fm.Quaternion(x=0.0, y=math.sqrt(0.5), z=0.0, w=math.sqrt(0.5))  # z -> x
    return fm.SceneEntity(
        timestamp=fm.Timestamp(0, 0), frame_id=name, id=name, frame_locked=True,
        cylinders=[fm.CylinderPrimitive(
            pose=fm.Pose(position=fm.Vector3(x=0.5 * length), orientation=along_x),
            size=fm.Vector3(x=0.05, y=0.05, z=length), bottom_scale=1.0, top_scale=1.0,
            color=color)],
        spheres=[fm.SpherePrimitive(
            pose=fm.Pose(position=fm.Vector3(x=length), orientation=_IDENTITY),
            size=fm.Vector3(x=mass_radius, y=mass_radius, z=mass_radius),
            color=_color(0.15, 0.15, 0.15))],
    )


def _points(xy: np.ndarray) -> list[fm.Point3]:
    """Task-space points (N, 2) -> Foxglove points in the world x-z plane."""
    return [fm.Point3(x=x, y=0.0, z=y) for x, y in xy.tolist()]


def _line(name: str, points: list[fm.Point3], ts: fm.Timestamp, color: fm.Color,
          thickness: float) -> fm.SceneEntity:
    return fm.SceneEntity(
        timestamp=ts, frame_id="world", id=name,
        lines=[fm.LinePrimitive(
            type=fm.LinePrimitiveLineType.LineStrip, thickness=thickness, scale_invariant=True,
            pose=fm.Pose(position=fm.Vector3(), orientation=_IDENTITY),
            points=points, color=color)],
    )


def _payload_entity(ts: fm.Timestamp, held: Payload) -> fm.SceneEntity:
    """The held payload at the tool point (``offset`` along and across link 2 from the tip),
    the tool point itself and its label "tool"."""
    size = 0.06 + 0.03 * held.mass ** (1 / 3)
    along, across = held.offset
    at = fm.Pose(position=fm.Vector3(x=along, y=0.0, z=across), orientation=_IDENTITY)
    label = fm.Pose(position=fm.Vector3(x=along, y=0.0, z=across + 0.6 * size + 0.05),
                    orientation=_IDENTITY)
    return fm.SceneEntity(
        timestamp=ts, frame_id=S.TIP_FRAME, id=S.PAYLOAD_ENTITY, frame_locked=True,
        spheres=[fm.SpherePrimitive(pose=at, size=fm.Vector3(x=size, y=size, z=size),
                                    color=_color(0.6, 0.2, 0.7, 0.8)),
                 fm.SpherePrimitive(pose=at, size=fm.Vector3(x=0.025, y=0.025, z=0.025),
                                    color=_color(0.05, 0.05, 0.05))],
        texts=[fm.TextPrimitive(pose=label, billboard=True, font_size=12.0,
                                scale_invariant=True, color=_color(0.9, 0.9, 0.9),
                                text=S.TOOL_LABEL)])


def viewer_messages(result: RunResult, n: int, *, arm: ArmParams, payload0: Payload | None,
                    viewer_rate: float) -> list[tuple[int, str, bytes]]:
    """(log_time ns, topic, bytes) of /tf, /scene and /events, in time order, for the first
    ``n`` rows of ``result``."""
    out: list[tuple[int, str, bytes]] = []
    if n > 0:
        stride = max(1, round(1.0 / (viewer_rate * result.dt)))
        rows = np.arange(0, n, stride)
        q = result.q[rows]
        held = payload_per_row(result.t[rows], payload0, changes_from_records(result.events))
        constant = fm.SceneUpdate(entities=[
            _link_entity("link1", arm.L1, 0.12, _color(0.2, 0.45, 0.8)),
            _link_entity("link2", arm.L2, 0.10, _color(0.2, 0.7, 0.45)),
            _line("desired_path", _points(result.x_des[: n: max(1, n // 400)]), fm.Timestamp(0, 0),
                  _color(1.0, 0.6, 0.0, 0.8), 2.0)]).encode()
        tip_points = _points(result.x[rows])  # the measured point, at the viewer rows
        trail = max(2, round(_TRAIL_S / (stride * result.dt)))  # viewer rows
        red = _color(0.9, 0.1, 0.1)
        for i, k in enumerate(rows.tolist()):
            tk = float(result.t[k])
            ts, ns = _stamp(tk), _ns(tk)
            a1, a2 = q[i].tolist()
            transforms = [
                fm.FrameTransform(timestamp=ts, parent_frame_id="world", child_frame_id="link1",
                                  translation=fm.Vector3(), rotation=_about_minus_y(a1)),
                fm.FrameTransform(timestamp=ts, parent_frame_id="link1", child_frame_id="link2",
                                  translation=fm.Vector3(x=arm.L1), rotation=_about_minus_y(a2)),
                fm.FrameTransform(timestamp=ts, parent_frame_id="link2", child_frame_id=S.TIP_FRAME,
                                  translation=fm.Vector3(x=arm.L2), rotation=_IDENTITY),
            ]
            entities = [_line("tip_trail", tip_points[max(0, i - trail): i + 1], ts, red, 3.0)]
            deletions = []
            payload = held[i]
            if payload is not None:
                entities.append(_payload_entity(ts, payload))
            else:
                deletions.append(fm.SceneEntityDeletion(
                    timestamp=ts, type=fm.SceneEntityDeletionType.MatchingId,
                    id=S.PAYLOAD_ENTITY))
            out.append((ns, S.TF, fm.FrameTransforms(transforms=transforms).encode()))
            out.append((ns, S.SCENE, constant + fm.SceneUpdate(
                deletions=deletions, entities=entities).encode()))
    out.extend(event_messages(result))
    out.sort(key=lambda m: m[0])  # stable: /tf before /scene at one time, events after
    return out


def event_messages(result: RunResult) -> list[tuple[int, str, bytes]]:
    """/events: one foxglove.Log per event record, "[kind] message"."""
    return [(_ns(ev.t), S.EVENTS, fm.Log(
        timestamp=_stamp(ev.t), level=_LEVELS.get(ev.level, fm.LogLevel.Info),
        message=f"[{ev.kind}] {ev.message}", name="afsmc").encode()) for ev in result.events]
