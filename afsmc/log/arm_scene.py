"""The viewer topics of any arm: /tf, the model's kinematic tree, from MuJoCo's poses; /scene
from the model's geoms, the desired path and the tool trail; /events.

The model is the log's own (``model.xml``, as compiled): at each viewer row the logged joint
angles are set on it and ``mj_kinematics`` gives every body's world pose (xpos, xquat). /tf is
the tree a robot's is: one transform per body, from its parent body's frame (``world`` for a
child of the world body) to its own, frame ids the body names, the pose relative to the parent
inv(parent) * child; parents come first (MuJoCo numbers a parent before its children). Each
geom is drawn in its body's frame (capsules and cylinders as cylinders, spheres, boxes), encoded
once; the updates append the tool trail. Task-space points of a planar arm (m = 2) lie in the
plane of its ``task_axes``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from afsmc.log import contract as S
from afsmc.log.scene import _color, _line, _ns, _stamp, event_messages
from afsmc.sim.result import RunResult
from foxglove import messages as fm

__all__ = ["arm_viewer_messages", "body_frames", "relative_poses"]

_TRAIL_S = 2.0


def _world(points: np.ndarray, axes: tuple[int, ...]) -> list[fm.Point3]:
    full = np.zeros((len(points), 3))
    full[:, list(axes)] = points
    return [fm.Point3(x=a, y=b, z=c) for a, b, c in full.tolist()]


def _pose(pos, quat) -> fm.Pose:
    w, x, y, z = (float(v) for v in quat)
    return fm.Pose(position=fm.Vector3(x=float(pos[0]), y=float(pos[1]), z=float(pos[2])),
                   orientation=fm.Quaternion(x=x, y=y, z=z, w=w))


def body_frames(model: mujoco.MjModel) -> list[str]:
    """The frame id of each body, by body id: its name (``body<id>`` for an unnamed one);
    the world body's is ``world``."""
    return ["world"] + [model.body(b).name or f"body{b}" for b in range(1, model.nbody)]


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
                cubes.append(fm.CubePrimitive(pose=pose, size=fm.Vector3(
                    x=2 * float(size[0]), y=2 * float(size[1]), z=2 * float(size[2])),
                    color=color))
        if cylinders or spheres or cubes:
            out.append(fm.SceneEntity(timestamp=fm.Timestamp(0, 0), frame_id=name, id=name,
                                      frame_locked=True, cylinders=cylinders, spheres=spheres,
                                      cubes=cubes))
    return out


def arm_viewer_messages(result: RunResult, n: int, *, model_xml: str,
                        viewer_rate: float) -> list[tuple[int, str, bytes]]:
    """(log_time ns, topic, bytes) of /tf, /scene and /events for the first ``n`` rows."""
    out: list[tuple[int, str, bytes]] = []
    if n > 0:
        model = mujoco.MjModel.from_xml_string(model_xml)
        data = mujoco.MjData(model)
        joints: tuple[str, ...] = tuple(result.info["joints"])  # type: ignore[arg-type]
        axes: tuple[int, ...] = tuple(result.info["task_axes"])  # type: ignore[arg-type]
        qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
        stride = max(1, round(1.0 / (viewer_rate * result.dt)))
        rows = np.arange(0, n, stride)
        constant = fm.SceneUpdate(entities=[*_geom_entities(model), _line(
            "desired_path", _world(result.x_des[: n: max(1, n // 400)], axes),
            fm.Timestamp(0, 0), _color(1.0, 0.6, 0.0, 0.8), 2.0)]).encode()
        tool = _world(result.x[rows], axes)
        trail = max(2, round(_TRAIL_S / (stride * result.dt)))
        red = _color(0.9, 0.1, 0.1)
        frames = body_frames(model)
        parents = [frames[p] for p in model.body_parentid[1:]]
        for i, k in enumerate(rows.tolist()):
            tk = float(result.t[k])
            ts = _stamp(tk)
            data.qpos[qpos] = result.q[k]
            mujoco.mj_kinematics(model, data)
            transforms = [fm.FrameTransform(
                timestamp=ts, parent_frame_id=parent, child_frame_id=child,
                translation=fm.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                rotation=fm.Quaternion(x=float(q[1]), y=float(q[2]), z=float(q[3]),
                                       w=float(q[0])))
                for parent, child, p, q in zip(parents, frames[1:], *relative_poses(model, data),
                                               strict=True)]
            out.append((_ns(tk), S.TF, fm.FrameTransforms(transforms=transforms).encode()))
            out.append((_ns(tk), S.SCENE, constant + fm.SceneUpdate(entities=[
                _line("tip_trail", tool[max(0, i - trail): i + 1], ts, red, 3.0)]).encode()))
    out.extend(event_messages(result))
    out.sort(key=lambda m: m[0])
    return out
