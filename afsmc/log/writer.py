"""RunResult -> MCAP file with Foxglove schemas, written atomically (temporary file, rename).

Messages are encoded in bulk from the result's arrays: rows become Python lists once, each
JSON message is one ``orjson.dumps`` of a small dict, and foxglove-sdk's Rust writer does the
chunking and zstd compression.
"""

from __future__ import annotations

import math
import os
from contextlib import suppress
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import orjson
from foxglove.mcap import MCAPCompression, MCAPWriteOptions

import foxglove
from afsmc.log import contract as S
from afsmc.sim.result import RunResult
from foxglove import channels as fch
from foxglove import messages as fm

__all__ = ["write"]

_LEVELS = {"info": fm.LogLevel.Info, "warning": fm.LogLevel.Warning, "error": fm.LogLevel.Error}


def _ns(t: float) -> int:
    return round(t * 1e9)


def _stamp(t: float) -> fm.Timestamp:
    ns = _ns(t)
    return fm.Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def _about_minus_y(angle: float) -> fm.Quaternion:
    """Rotation by ``angle`` about -y (the hinge axis of the model)."""
    return fm.Quaternion(x=0.0, y=-math.sin(0.5 * angle), z=0.0, w=math.cos(0.5 * angle))


def _finite_rows(result: RunResult) -> int:
    """Rows up to the first non-finite value: NaN/Inf never reach the file."""
    bad = np.zeros(result.steps, dtype=bool)
    for arr in (*result.series.values(), *result.terms.values(), result.state):
        if arr.size:
            bad |= ~np.all(np.isfinite(arr.reshape(len(arr), -1)), axis=1)
    return int(np.argmax(bad)) if bad.any() else result.steps


def _payload_timeline(result: RunResult) -> list[tuple[float, dict | None]]:
    timeline: list[tuple[float, dict | None]] = [(0.0, result.info.get("payload0"))]  # type: ignore[list-item]
    for ev in result.events:
        if ev.kind == "grasp":
            timeline.append((ev.t, dict(ev.data)))
        elif ev.kind == "release":
            timeline.append((ev.t, None))
    return timeline


def _held_at(timeline, t: float) -> dict | None:
    held = None
    for t_ev, payload in timeline:
        if t_ev <= t + 1e-12:
            held = payload
    return held


def _color(r: float, g: float, b: float, a: float = 1.0) -> fm.Color:
    return fm.Color(r=r, g=g, b=b, a=a)


def _link_entity(name: str, frame: str, length: float, mass_radius: float, ts, color) -> Any:
    along_x = fm.Quaternion(x=0.0, y=math.sqrt(0.5), z=0.0, w=math.sqrt(0.5))  # z -> x
    return fm.SceneEntity(
        timestamp=ts, frame_id=frame, id=name, frame_locked=True,
        cylinders=[fm.CylinderPrimitive(
            pose=fm.Pose(position=fm.Vector3(x=0.5 * length), orientation=along_x),
            size=fm.Vector3(x=0.05, y=0.05, z=length), bottom_scale=1.0, top_scale=1.0,
            color=color)],
        spheres=[fm.SpherePrimitive(
            pose=fm.Pose(position=fm.Vector3(x=length), orientation=fm.Quaternion(w=1.0)),
            size=fm.Vector3(x=mass_radius, y=mass_radius, z=mass_radius),
            color=_color(0.15, 0.15, 0.15))],
    )


def _points(xy: np.ndarray) -> list[Any]:
    """Task-space points (x, y) -> Foxglove points in the world x-z plane."""
    return [fm.Point3(x=x, y=0.0, z=y) for x, y in xy.tolist()]


def _line(name: str, points: list[Any], ts, color, thickness: float) -> Any:
    return fm.SceneEntity(
        timestamp=ts, frame_id="world", id=name,
        lines=[fm.LinePrimitive(
            type=fm.LinePrimitiveLineType.LineStrip, thickness=thickness, scale_invariant=True,
            pose=fm.Pose(position=fm.Vector3(), orientation=fm.Quaternion(w=1.0)),
            points=points,
            color=color)],
    )


def write(
    path: Path | str,
    result: RunResult,
    *,
    scenario_yaml: str,
    model_xml: str | None,
    metrics: dict[str, float],
    every: int = 1,
    viewer_rate: float = 50.0,
    version: str = "",
) -> Path:
    """Write ``result`` to ``path`` (atomically). Returns the path. See ``schemas`` for topics."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.tmp-{os.getpid()}")
    with suppress(FileNotFoundError):
        tmp.unlink()
    try:
        _write(tmp, result, scenario_yaml=scenario_yaml, model_xml=model_xml, metrics=metrics,
               every=every, viewer_rate=viewer_rate, version=version)
        os.replace(tmp, final)
    except BaseException:
        with suppress(FileNotFoundError):
            tmp.unlink()
        raise
    return final


def _write(tmp: Path, result: RunResult, *, scenario_yaml, model_xml, metrics, every,
           viewer_rate, version) -> None:
    ctx = foxglove.Context()
    options = MCAPWriteOptions(compression=MCAPCompression.Zstd, compression_threads=0)
    writer = foxglove.open_mcap(str(tmp), context=ctx, writer_options=options)
    with writer:
        joint_ch = fch.JointStatesChannel(S.JOINT_STATES, context=ctx)
        tf_ch = fch.FrameTransformsChannel(S.TF, context=ctx)
        scene_ch = fch.SceneUpdateChannel(S.SCENE, context=ctx)
        events_ch = fch.LogChannel(S.EVENTS, context=ctx)
        labels = tuple(result.state_labels)
        term_names = tuple(result.terms)
        task_ch = foxglove.Channel(S.TASK, schema=S.task_schema(), context=ctx)
        control_ch = foxglove.Channel(S.CONTROL, schema=S.control_schema(term_names), context=ctx)
        adapt_ch = foxglove.Channel(S.ADAPTATION, schema=S.adaptation_schema(labels), context=ctx)
        dist_ch = foxglove.Channel(S.DISTURBANCE, schema=S.disturbance_schema(), context=ctx)

        n = _finite_rows(result)
        t = result.t[:n].tolist()
        rows = {k: v[:n].tolist() for k, v in result.series.items()}
        terms = {k: v[:n].tolist() for k, v in result.terms.items()}
        state = result.state[:n].tolist()
        dumps = orjson.dumps
        for k in range(0, n, every):
            ns = _ns(t[k])
            tk = t[k]
            task_ch.log(dumps({"t": tk, "x": rows["x"][k], "x_des": rows["x_des"][k],
                               "xd": rows["xd"][k], "xd_des": rows["xd_des"][k],
                               "e": rows["e"][k], "s": rows["s"][k]}), log_time=ns)
            msg = {"t": tk, "F": rows["F"][k], "tau": rows["tau"][k]}
            for name in term_names:
                msg[name] = terms[name][k]
            control_ch.log(dumps(msg), log_time=ns)
            adapt_ch.log(dumps({"t": tk, "state": dict(zip(labels, state[k], strict=True))}),
                         log_time=ns)
            dist_ch.log(dumps({"t": tk, "F_ext": rows["F_ext"][k],
                               "tau_ext": rows["tau_ext"][k]}), log_time=ns)
            q, qd, tau = rows["q"][k], rows["qd"][k], rows["tau"][k]
            joint_ch.log(fm.JointStates(timestamp=_stamp(tk), joints=[
                fm.JointState(name=S.JOINT_NAMES[i], position=q[i], velocity=qd[i],
                              effort=tau[i]) for i in range(2)]), log_time=ns)

        _write_viewer(tf_ch, scene_ch, result, n, viewer_rate)
        for ev in result.events:
            level = _LEVELS.get(ev.level, fm.LogLevel.Info)
            events_ch.log(fm.Log(timestamp=_stamp(ev.t), level=level,
                                 message=f"[{ev.kind}] {ev.message}", name="afsmc"),
                          log_time=_ns(ev.t))

        writer.write_metadata(S.METADATA_RUN, {
            "scenario": result.name, "controller": result.controller,
            "seed": str(result.info.get("seed", "")), "status": result.status,
            "message": result.message, "afsmc_version": version,
            "mujoco_version": mujoco.__version__, "dt": repr(result.dt),
            "steps": str(n), "every": str(every),
            "backend": str(result.info.get("backend", "")),
            "state_labels": orjson.dumps(list(labels)).decode(),
            "term_names": orjson.dumps(list(term_names)).decode(),
            "adaptive_parameters": str(result.info.get("adaptive_parameters", "")),
            "fuzzy_rules": str(result.info.get("fuzzy_rules", "")),
        })
        writer.write_metadata(S.METADATA_METRICS, {k: repr(float(v)) for k, v in metrics.items()})
        writer.write_metadata(S.METADATA_EVENTS, {"events": orjson.dumps([
            {"t": ev.t, "step": ev.step, "kind": ev.kind, "message": ev.message,
             "level": ev.level, "data": ev.data} for ev in result.events]).decode()})

        now = 0
        writer.attach(log_time=now, create_time=now, name=S.ATTACHMENT_SCENARIO,
                      media_type="application/yaml", data=scenario_yaml.encode())
        if model_xml:
            writer.attach(log_time=now, create_time=now, name=S.ATTACHMENT_MODEL,
                          media_type="application/xml", data=model_xml.encode())


def _write_viewer(tf_ch, scene_ch, result: RunResult, n: int, viewer_rate: float) -> None:
    """/tf and /scene at about ``viewer_rate`` Hz: the arm, the desired path, a 2 s tip trail."""
    if n == 0:
        return
    arm = result.info["arm"]
    L1, L2 = float(arm["L1"]), float(arm["L2"])  # type: ignore[index]
    stride = max(1, round(1.0 / (viewer_rate * result.dt)))
    timeline = _payload_timeline(result)
    path_pts = _points(result.x_des[: n : max(1, n // 400)])  # built once, sent at every update
    x = result.x[:n]
    trail_len = max(2, round(2.0 / (stride * result.dt)))
    blue, green = _color(0.2, 0.45, 0.8), _color(0.2, 0.7, 0.45)
    for k in range(0, n, stride):
        tk = float(result.t[k])
        ts, ns = _stamp(tk), _ns(tk)
        q1, q2 = float(result.q[k, 0]), float(result.q[k, 1])
        held = _held_at(timeline, tk)
        transforms = [
            fm.FrameTransform(timestamp=ts, parent_frame_id="world", child_frame_id="link1",
                              translation=fm.Vector3(), rotation=_about_minus_y(q1)),
            fm.FrameTransform(timestamp=ts, parent_frame_id="link1", child_frame_id="link2",
                              translation=fm.Vector3(x=L1), rotation=_about_minus_y(q2)),
            fm.FrameTransform(timestamp=ts, parent_frame_id="link2", child_frame_id="tip",
                              translation=fm.Vector3(x=L2), rotation=fm.Quaternion(w=1.0)),
        ]
        entities = [
            _link_entity("link1", "link1", L1, 0.12, ts, blue),
            _link_entity("link2", "link2", L2, 0.10, ts, green),
            _line("desired_path", path_pts, ts, _color(1.0, 0.6, 0.0, 0.8), 2.0),
            _line("tip_trail", _points(x[max(0, k - trail_len * stride): k + 1: stride]), ts,
                  _color(0.9, 0.1, 0.1), 3.0),
        ]
        deletions = []
        if held is not None:
            along, across = held["offset"]
            transforms.append(fm.FrameTransform(
                timestamp=ts, parent_frame_id="tip", child_frame_id="tool",
                translation=fm.Vector3(x=float(along), z=float(across)),
                rotation=fm.Quaternion(w=1.0)))
            size = 0.06 + 0.03 * float(held["mass"]) ** (1 / 3)
            entities.append(fm.SceneEntity(
                timestamp=ts, frame_id="tool", id="payload", frame_locked=True,
                spheres=[fm.SpherePrimitive(
                    pose=fm.Pose(position=fm.Vector3(), orientation=fm.Quaternion(w=1.0)),
                    size=fm.Vector3(x=size, y=size, z=size), color=_color(0.6, 0.2, 0.7))]))
        else:
            deletions.append(fm.SceneEntityDeletion(
                timestamp=ts, type=fm.SceneEntityDeletionType.MatchingId, id="payload"))
        tf_ch.log(fm.FrameTransforms(transforms=transforms), log_time=ns)
        scene_ch.log(fm.SceneUpdate(deletions=deletions, entities=entities), log_time=ns)
