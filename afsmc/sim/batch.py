"""Many runs stepped together: B arms in one MjModel, one compiled loop (afsmc.sim.engine).

Each member is its own copy of the arm's MJCF (``afsmc.arm.mjcf.build_spec`` with its own
true parameters and payload), attached side by side in one model: its own bodies, joints,
actuators and sensors, no contacts, so the members never touch. MuJoCo integrates every tree
on its own, and a member's numbers are the numbers of the same arm alone (tests/
test_engine_batch.py holds q, qd, tau equal to the single run's, bit for bit). What only a
picture needs (the light, the base and link capsules, the elbow and tip sites, the joint
sensors) is left out of the batch model: none of it has mass or enters the dynamics.

``simulate_batch`` takes the arguments of ``simulate.simulate`` for each member; the members
share the time step, the number of steps, the substeps and gravity (``batch_key`` says
which runs can share a batch).
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from afsmc.arm.mjcf import ModelIds, build_spec
from afsmc.arm.params import ArmParams, Payload, PlantEffects
from afsmc.sim import engine
from afsmc.sim.result import RunResult
from afsmc.sim.simulate import engine_support

__all__ = ["BatchModel", "batch_key", "simulate_batch"]

VISUAL_ONLY = {"geom": ("base", "link1_geom", "link2_geom"), "site": ("elbow", "tip"),
               "sensor": ("q1_pos", "q2_pos", "q1_vel", "q2_vel")}


def batch_key(run: Mapping[str, Any]) -> tuple | None:
    """Runs with the same key can share a batch; None: this run needs the readable loop."""
    if engine_support(**run) is not None:
        return None
    effects = getattr(run["plant"], "effects", None)
    if effects is not None and effects != PlantEffects():  # the batch model has none: alone
        return None
    n = round(run["duration"] / run["dt"]) + 1
    return (n, float(run["dt"]), int(run.get("substeps", 1)),
            float(run["plant"].true_params.g), float(run["plant"].timestep))


def _member_spec(arm: ArmParams, payload: Payload | None, timestep: float) -> mujoco.MjSpec:
    spec = build_spec(arm, payload=payload, timestep=timestep)
    for light in list(spec.lights):
        spec.delete(light)
    for kind, names in VISUAL_ONLY.items():
        for name in names:
            spec.delete(getattr(spec, kind)(name))
    return spec


class BatchModel:
    """B arms in one compiled model, with per-member payload edits.

    The B-member model is compiled once per (B, time step, gravity) from one template arm and
    cached; each member's own numbers are then written into its bodies and sites (exactly the
    fields ``build_spec`` sets from the parameters and the payload, read from a single-arm
    model so built) and ``mj_setConst`` derives the rest, as the compiler does.
    """

    def __init__(self, arms: Sequence[tuple[ArmParams, Payload | None]], timestep: float):
        g = arms[0][0].g
        template = _template(len(arms), float(timestep), float(g))
        self.model = copy.copy(template.model)
        self.data = mujoco.MjData(self.model)
        self.arms = [a for a, _ in arms]
        self.timestep = timestep
        self.layout = template.layout
        self._fields = template.fields
        for b, (arm, payload) in enumerate(arms):
            self._write(b, _alone(arm, payload, timestep))
        self.commit_payloads()

    def _write(self, b: int, alone: mujoco.MjModel) -> None:
        m, ids = self.model, ModelIds.of(alone)
        f = self._fields[b]
        m.body_pos[f["link2"]] = alone.body_pos[ids.link2]
        for name, src in (("link1", ids.link1), ("link2", ids.link2), ("payload", ids.payload)):
            m.body_mass[f[name]] = alone.body_mass[src]
            m.body_ipos[f[name]] = alone.body_ipos[src]
            m.body_inertia[f[name]] = alone.body_inertia[src]
        m.body_pos[f["payload"]] = alone.body_pos[ids.payload]
        m.site_pos[f["tool"]] = alone.site_pos[ids.tool_site]

    def set_payload(self, b: int, payload: Payload | None) -> None:
        """Member b grasps ``payload`` (None: releases), as ``mjcf.apply_payload`` does."""
        self._write(b, _alone(self.arms[b], payload, self.timestep))

    def commit_payloads(self) -> None:
        """MuJoCo's derived constants after edits, keeping the state (as apply_payload)."""
        d = self.data
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        mujoco.mj_setConst(self.model, d)
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(self.model, d)


def _alone(arm: ArmParams, payload: Payload | None, timestep: float) -> mujoco.MjModel:
    return build_spec(arm, payload=payload, timestep=timestep).compile()


@dataclass(frozen=True)
class _Template:
    model: mujoco.MjModel
    layout: np.ndarray
    fields: list[dict[str, int]]


@functools.lru_cache(maxsize=4)
def _template(B: int, timestep: float, g: float) -> _Template:
    from afsmc.arm.params import TABLE1_TRUE

    arm = TABLE1_TRUE.replace(g=g)
    parent = mujoco.MjSpec()
    first = build_spec(arm, timestep=timestep)
    parent.option.timestep = first.option.timestep
    parent.option.integrator = first.option.integrator
    parent.option.gravity = first.option.gravity
    parent.option.disableflags = first.option.disableflags
    parent.compiler.degree = first.compiler.degree
    member = _member_spec(arm, None, timestep)
    for i in range(B):
        parent.attach(member.copy(), prefix=f"m{i}_", frame=parent.worldbody.add_frame())
    m = parent.compile()
    rows, fields = [], []
    for i in range(B):
        q1 = m.joint(f"m{i}_q1").id
        tool = m.site(f"m{i}_tool").id
        rows.append([m.jnt_qposadr[q1], m.jnt_dofadr[q1], m.actuator(f"m{i}_tau1").id, tool,
                     m.body_rootid[m.site_bodyid[tool]],
                     m.sensor_adr[m.sensor(f"m{i}_tip_pos").id],
                     m.sensor_adr[m.sensor(f"m{i}_tip_vel").id]])
        fields.append({"link1": m.body(f"m{i}_link1").id, "link2": m.body(f"m{i}_link2").id,
                       "payload": m.body(f"m{i}_payload").id, "tool": tool})
    return _Template(m, np.array(rows, dtype=np.int64), fields)


def simulate_batch(runs: Sequence[Mapping[str, Any]], *, full: bool = True,
                   progress=None) -> list[RunResult]:
    """Run B simulate() argument sets together; results in order, each as ``simulate`` gives
    it (``full=False``: only x, x_des, e and tau are recorded, for metrics)."""
    keys = {batch_key(r) for r in runs}
    if None in keys or len(keys) != 1:
        raise ValueError("simulate_batch: the runs need the compiled engine and one "
                         "time step, length, substeps and gravity (see batch_key)")
    n, dt, substeps, _, timestep = keys.pop()  # type: ignore[misc]
    t = np.arange(n) * dt
    batch = BatchModel([(r["plant"].true_params, r["plant"].payload) for r in runs], timestep)
    members = []
    for r in runs:
        T_dX = r.get("T_dX")
        noise = r.get("sensor_noise")
        lim = r.get("torque_limit")
        members.append(engine.Member(
            controller=r["controller"], x_ref=np.concatenate(r["trajectory"].sample(t), axis=1),
            F_ext=-(np.zeros((n, 2)) if T_dX is None else np.asarray(T_dX, dtype=float)),
            noise=None if noise is None else np.asarray(noise).reshape(n, 8),
            q0=np.asarray(r["q0"], dtype=float), qd0=np.asarray(r["qd0"], dtype=float),
            torque_limit=None if lim is None else np.asarray(lim, dtype=float),
            feedback=r.get("feedback", "sensor"), events=tuple(r.get("events", ())),
            max_error=r.get("max_error", 0.5), max_torque=r.get("max_torque", 1e5),
            name=r.get("name", "run")))
    results = engine.run_members(
        batch.model, batch.data, batch.layout, members, dt=dt, n=n, substeps=substeps,
        full=full, set_payload=batch.set_payload, commit_payloads=batch.commit_payloads,
        progress=progress, info={"substeps": substeps, "batch_size": len(runs)})
    if any(_bad_state_warnings(batch.data)):  # counted since run_members' mj_resetData
        # MuJoCo reset the whole batch's state on one member's bad value: run each alone
        raise BatchReset("MuJoCo reset the batch (bad qpos/qvel/qacc)")
    for r, res in zip(runs, results, strict=True):
        res.info["feedback"] = r.get("feedback", "sensor")
    return results


class BatchReset(RuntimeError):
    """MuJoCo's own checks reset the batch's mjData: the members must be run alone."""


def _bad_state_warnings(d: mujoco.MjData) -> tuple[int, ...]:
    W = mujoco.mjtWarning
    return tuple(int(d.warning[w].number) for w in (W.mjWARN_BADQPOS, W.mjWARN_BADQVEL,
                                                    W.mjWARN_BADQACC))
