"""The viewer topics of every arm: /tf, the model's kinematic tree, from MuJoCo's poses; /scene
from the model's geoms, the desired path, the tool trail and the held payload; /events.

The model is the log's own (``model.xml``, as compiled): at each viewer row the logged joint
angles are set on it and ``mj_kinematics`` gives every body's world pose. /tf is the tree a
robot's is: one transform per body, from its parent body's frame (``world`` for a child of the
world body) to its own, frame ids the body names, the pose relative to the parent
inv(parent) * child; parents come first (MuJoCo numbers a parent before its children). Each
geom is drawn in its body's frame (capsules and cylinders as cylinders, spheres, boxes), encoded
once; each update appends its own entities (the tool trail, the payload) to those bytes, which
protobuf reads as one SceneUpdate. Task-space points of a planar arm (m = 2) lie in the plane of
its ``task_axes`` (the paper's arm: world x-z).

The tool point is no frame (a viewer keeps a frame's last transform forever): the ``payload``
entity, locked to the frame of the body that holds the grasp (``info["grasp_frame"]``, a site
or a body: the paper arm's link-2 tip, another arm's tool), draws the payload at its offset
there, the measured tool point and its label, and is deleted at a release.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from afsmc.log import contract as S
from afsmc.sim.events import changes_from_records, payload_per_row
from afsmc.sim.result import RunResult
from foxglove import messages as fm

__all__ = ["body_frames", "event_messages", "relative_poses", "viewer_messages"]

_LEVELS = {"info": fm.LogLevel.Info, "warning": fm.LogLevel.Warning, "error": fm.LogLevel.Error}
_IDENTITY = fm.Quaternion(w=1.0)
_TRAIL_S = 2.0  # the tool trail shows the last 2 s


def _ns(t: float) -> int:
    return round(t * 1e9)


def _stamp(t: float) -> fm.Timestamp:
    ns = _ns(t)
    return fm.Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def _color(r: float, g: float, b: float, a: float = 1.0) -> fm.Color:
    return fm.Color(r=r, g=g, b=b, a=a)


def _embed(points: np.ndarray, axes: tuple[int, ...], plane: np.ndarray) -> np.ndarray:
    """Task-space points (N, m) as world points (N, 3), off-axis coordinates from ``plane``
    (a pose task's rows: their position part, the first len(axes) columns)."""
    full = np.tile(plane, (len(points), 1))
    full[:, list(axes)] = points[:, :len(axes)]
    return full


def _points(world: np.ndarray) -> list[fm.Point3]:
    return [fm.Point3(x=a, y=b, z=c) for a, b, c in world.tolist()]


def _vec(p) -> fm.Vector3:
    return fm.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _pose(pos, quat) -> fm.Pose:
    w, x, y, z = (float(v) for v in quat)
    return fm.Pose(position=_vec(pos), orientation=fm.Quaternion(x=x, y=y, z=z, w=w))


def _line(name: str, points: list[fm.Point3], ts: fm.Timestamp, color: fm.Color,
          thickness: float) -> fm.SceneEntity:
    return fm.SceneEntity(
        timestamp=ts, frame_id="world", id=name,
        lines=[fm.LinePrimitive(
            type=fm.LinePrimitiveLineType.LineStrip, thickness=thickness, scale_invariant=True,
            pose=fm.Pose(position=fm.Vector3(), orientation=_IDENTITY),
            points=points, color=color)],
    )


def body_frames(model: mujoco.MjModel) -> list[str]:
    """The frame id of each body, by body id: its name (``body<id>`` for an unnamed one);
    the world body's is ``world``."""
    return ["world"] + [model.body(b).name or f"body{b}" for b in range(1, model.nbody)]


def _world_frame(ts: Any, child: str, p: np.ndarray, q: np.ndarray) -> fm.FrameTransform:
    """A frame ``child`` at position p (3,) and quaternion q (w, x, y, z) in the world."""
    return fm.FrameTransform(timestamp=ts, parent_frame_id=S.WORLD_FRAME, child_frame_id=child,
                             translation=_vec(p), rotation=fm.Quaternion(
                                 x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])))


def relative_poses(model: mujoco.MjModel, data: mujoco.MjData
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Each body's pose in its parent body's frame from the world poses of ``data`` (after
    ``mj_kinematics``): positions (nbody - 1, 3), quaternions w, x, y, z (nbody - 1, 4), of
    bodies 1 .. nbody - 1; p = R_parent^T (x - x_parent), quat = conj(quat_parent) quat."""
    pos, quat = np.zeros((model.nbody - 1, 3)), np.zeros((model.nbody - 1, 4))
    inv = np.zeros(4)
    for b in range(1, model.nbody):
        p = model.body_parentid[b]
        mujoco.mju_negQuat(inv, data.xquat[p])
        mujoco.mju_mulQuat(quat[b - 1], inv, data.xquat[b])
        pos[b - 1] = data.xmat[p].reshape(3, 3).T @ (data.xpos[b] - data.xpos[p])
    return pos, quat


def _geom_entities(model: mujoco.MjModel) -> list[fm.SceneEntity]:
    """One entity per body with geoms (the world body's too), in the body's frame."""
    out = []
    frames = body_frames(model)
    for b in range(model.nbody):
        name = frames[b]
        cylinders, spheres, cubes = [], [], []
        for g in np.flatnonzero(model.geom_bodyid == b):
            pose, size = _pose(model.geom_pos[g], model.geom_quat[g]), model.geom_size[g]
            r = model.geom_rgba[g]
            color = _color(float(r[0]), float(r[1]), float(r[2]), float(r[3]))
            kind = int(model.geom_type[g])  # an int: `np.int32 in (mjtGeom, ...)` is False
            if kind in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
                d = 2 * float(size[0])
                cylinders.append(fm.CylinderPrimitive(
                    pose=pose, size=fm.Vector3(x=d, y=d, z=2 * float(size[1])),
                    bottom_scale=1.0, top_scale=1.0, color=color))
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                d = 2 * float(size[0])
                spheres.append(fm.SpherePrimitive(pose=pose, size=fm.Vector3(x=d, y=d, z=d),
                                                  color=color))
            elif kind == mujoco.mjtGeom.mjGEOM_BOX:
                cubes.append(fm.CubePrimitive(pose=pose, size=_vec(2 * size), color=color))
        if cylinders or spheres or cubes:
            out.append(fm.SceneEntity(timestamp=fm.Timestamp(0, 0), frame_id=name, id=name,
                                      frame_locked=True, cylinders=cylinders, spheres=spheres,
                                      cubes=cubes))
    return out


class _Grasp:
    """Where a grasp is held: the body frame, the grasp point's pose in it (a site's, or the
    body's own origin) and the payload offsets (m, or m < 3 numbers on the task axes)."""

    def __init__(self, model: mujoco.MjModel, name: str, axes: tuple[int, ...]) -> None:
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if site >= 0:
            self.body, self.pos = int(model.site_bodyid[site]), model.site_pos[site].copy()
            self.rot = np.zeros(9)
            mujoco.mju_quat2Mat(self.rot, model.site_quat[site])
            self.rot = self.rot.reshape(3, 3)
        else:
            self.body, self.pos, self.rot = model.body(name).id, np.zeros(3), np.eye(3)
        self.axes = axes

    def local(self, offset) -> np.ndarray:
        """A payload offset (in the grasp frame) as a point of the body frame."""
        off = np.zeros(3)
        if len(offset) == 3:
            off[:] = offset
        else:  # a planar arm's offset lies on its task axes (the paper's: along, across)
            off[list(self.axes)] = offset
        return self.pos + self.rot @ off


def _payload_entity(ts: fm.Timestamp, frame: str, at: np.ndarray, tool: np.ndarray,
                    mass: float) -> fm.SceneEntity:
    """The held payload at ``at``, the measured tool point at ``tool`` and its label, in
    ``frame`` (points of that frame)."""
    size = 0.06 + 0.03 * mass ** (1 / 3)
    label = tool + np.array([0.0, 0.0, 0.6 * size + 0.05])
    return fm.SceneEntity(
        timestamp=ts, frame_id=frame, id=S.PAYLOAD_ENTITY, frame_locked=True,
        spheres=[fm.SpherePrimitive(pose=fm.Pose(position=_vec(at), orientation=_IDENTITY),
                                    size=fm.Vector3(x=size, y=size, z=size),
                                    color=_color(0.6, 0.2, 0.7, 0.8)),
                 fm.SpherePrimitive(pose=fm.Pose(position=_vec(tool), orientation=_IDENTITY),
                                    size=fm.Vector3(x=0.025, y=0.025, z=0.025),
                                    color=_color(0.05, 0.05, 0.05))],
        texts=[fm.TextPrimitive(pose=fm.Pose(position=_vec(label), orientation=_IDENTITY),
                                billboard=True, font_size=12.0, scale_invariant=True,
                                color=_color(0.9, 0.9, 0.9), text=S.TOOL_LABEL)])


def viewer_messages(result: RunResult, n: int, *, model_xml: str,
                    viewer_rate: float) -> list[tuple[int, str, bytes]]:
    """(log_time ns, topic, bytes) of /tf, /scene and /events, in time order, for the first
    ``n`` rows of ``result`` (``info``: its ``joints``, ``task_axes``, ``grasp_frame`` and
    ``payload0``)."""
    out: list[tuple[int, str, bytes]] = []
    if n > 0:
        model = mujoco.MjModel.from_xml_string(model_xml)
        data = mujoco.MjData(model)
        info = result.info
        joints: tuple[str, ...] = tuple(info["joints"])  # type: ignore[arg-type]
        # a log from before every arm was drawn so says nothing of its axes: the paper's arm
        axes: tuple[int, ...] = tuple(info.get("task_axes") or (0, 2))  # type: ignore[arg-type]
        grasp = _Grasp(model, str(info.get("grasp_frame") or "tip"), axes)
        qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
        stride = max(1, round(1.0 / (viewer_rate * result.dt)))
        rows = np.arange(0, n, stride)
        data.qpos[qpos] = result.q[0]
        mujoco.mj_kinematics(model, data)
        plane = data.xpos[grasp.body].copy()  # a planar arm's plane: its off-axis coordinate
        constant = fm.SceneUpdate(entities=[*_geom_entities(model), _line(
            "desired_path", _points(_embed(result.x_des[: n: max(1, n // 400)], axes, plane)),
            fm.Timestamp(0, 0), _color(1.0, 0.6, 0.0, 0.8), 2.0)]).encode()
        tool = _embed(result.x[rows], axes, plane)  # the measured point, at the viewer rows
        tool_points = _points(tool)
        p0: Any = info.get("payload0")
        held = payload_per_row(result.t[rows], None if not p0 else _Held(p0["mass"],
                                                                         p0["offset"]),
                               changes_from_records(result.events, payload=_Held))
        trail = max(2, round(_TRAIL_S / (stride * result.dt)))  # viewer rows
        red = _color(0.9, 0.1, 0.1)
        frames = body_frames(model)
        parents = [frames[p] for p in model.body_parentid[1:]]
        turning = (result.series["orientation"], result.series["orientation_des"]) \
            if "orientation" in result.series else None
        for i, k in enumerate(rows.tolist()):
            tk = float(result.t[k])
            ts, ns = _stamp(tk), _ns(tk)
            data.qpos[qpos] = result.q[k]
            mujoco.mj_kinematics(model, data)
            transforms = [fm.FrameTransform(
                timestamp=ts, parent_frame_id=parent, child_frame_id=child,
                translation=_vec(p), rotation=fm.Quaternion(x=float(q[1]), y=float(q[2]),
                                                            z=float(q[3]), w=float(q[0])))
                for parent, child, p, q in zip(parents, frames[1:], *relative_poses(model, data),
                                               strict=True)]
            if turning is not None:  # a pose or pointing task: the tool and target frames
                transforms += [_world_frame(ts, child, p, q) for child, p, q in (
                    (S.TOOL_FRAME, result.x[k, :3], turning[0][k]),
                    (S.TARGET_FRAME, result.x_des[k, :3], turning[1][k]))]
            entities = [_line("tip_trail", tool_points[max(0, i - trail): i + 1], ts, red, 3.0)]
            deletions = []
            payload = held[i]
            if payload is not None:
                body = grasp.body  # the measured point, as a point of the grasp body's frame
                at_tool = data.xmat[body].reshape(3, 3).T @ (tool[i] - data.xpos[body])
                entities.append(_payload_entity(ts, frames[body], grasp.local(payload.offset),
                                                at_tool, float(payload.mass)))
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


class _Held:
    """A payload held (kg; m, 2 or 3 numbers), as the log records it."""

    def __init__(self, mass: float, offset) -> None:
        self.mass, self.offset = float(mass), tuple(float(v) for v in offset)


def event_messages(result: RunResult) -> list[tuple[int, str, bytes]]:
    """/events: one foxglove.Log per event record, "[kind] message"."""
    return [(_ns(ev.t), S.EVENTS, fm.Log(
        timestamp=_stamp(ev.t), level=_LEVELS.get(ev.level, fm.LogLevel.Info),
        message=f"[{ev.kind}] {ev.message}", name="afsmc").encode()) for ev in result.events]
