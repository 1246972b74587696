"""The MuJoCo models the compiled engine steps: the true arms of B members and, for a law on
MuJoCo's nominal model, their nominal arms.

``MemberModels.single(plant, nominal)`` is one run on the plant's own model (and the law's own
nominal model): what the readable loop steps. ``MemberModels.batch(plants, nominals)`` attaches
B copies of the arm (``plant.side_by_side``: each member's own payload and true parameters)
side by side into one true model, and B copies of the nominal MJCF into one nominal model
(each member its own mis-estimation): each member keeps its bodies, joints and motors under
the prefix ``m<b>_``, and MuJoCo integrates every tree on its own, so a member's numbers are
those of the same arm alone (tests/test_engine_batch.py holds them equal, bit for bit).
Contacts must be off in the arm's model (``batchable`` says why not otherwise): members side
by side must never touch. A law on the paper arm's closed forms has no nominal model here:
the engine evaluates (11)-(12) itself.

The nominal models have contacts and constraints disabled: neither enters M, the bias
(``qfrc_bias``) or the Jacobians that the controller reads, and the engine skips their cost.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from afsmc.arm.chain import Chain
from afsmc.arm.mjcf import side_by_side
from afsmc.control.base import TaskSpaceController
from afsmc.sim.outcome import PayloadEvent

__all__ = ["Member", "MemberModels", "batchable", "stack_unique"]

_NO_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
_NOMINAL_OFF = _NO_CONTACT | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
#: (model, data, payload, prefix): a member's grasp or release, edited in a compiled model
PlacePayload = Callable[[mujoco.MjModel, mujoco.MjData, Any, str], None]


@functools.cache
def _placeholder() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """An empty model and its data, compiled once: the nominal model of a member whose law
    has closed forms (the engine never steps or reads it)."""
    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    return model, mujoco.MjData(model)


@dataclass
class Member:
    """One run of a batch, as plain values (the arguments of the readable loop)."""

    law: TaskSpaceController
    x_ref: np.ndarray  # (N, 3m): x_des, xd_des, xdd_des
    F_ext: np.ndarray  # (N, m)
    noise: np.ndarray | None  # (N, 2m + 2n): x, xd, q, qd noise, or None
    q0: np.ndarray
    qd0: np.ndarray
    torque_limit: np.ndarray | None  # (n,), the motors' ctrlrange included
    events: tuple[PayloadEvent, ...]
    max_error: float
    max_torque: float
    name: str
    substeps: int = 1  # physics steps per control period (the model's step is dt / substeps)
    control_delay: int = 0  # whole control periods between computing a torque and applying it
    quantization: tuple[float, float] = (0.0, 0.0)  # joint_position (rad), tip_position (m)
    nominal_fk: bool = False  # the tool point from the nominal model's kinematics of q
    frames: np.ndarray | None = None  # (N, 9): a pose task's R_d per step, row-major
    axis_frame: np.ndarray | None = None  # (3, 3): a pointed axis's Q


def batchable(model: mujoco.MjModel) -> str | None:
    """Why copies of this arm cannot share one model (None: they can)."""
    if np.any(model.dof_frictionloss > 0):
        return ("joint friction: a constraint the solver would solve for the members at once "
                "(to its tolerance, not each member's numbers alone): its runs go one at a time")
    if model.opt.disableflags & _NO_CONTACT:
        return None
    if np.any(model.geom_contype) or np.any(model.geom_conaffinity):
        return "the arm's geoms can touch (contacts enabled): its runs go one at a time"
    return None


def _rows(model: mujoco.MjModel, chain: Chain, prefix: str, actuators: Sequence[str]
          ) -> tuple[list[int], list[int], list[int], int, int]:
    j = [model.joint(prefix + name).id for name in chain.joints]
    kind = mujoco.mjtObj.mjOBJ_SITE if chain.tool_kind == "site" else mujoco.mjtObj.mjOBJ_BODY
    tool = mujoco.mj_name2id(model, kind, prefix + chain.tool)
    body = int(model.site_bodyid[tool]) if chain.tool_kind == "site" else tool
    return ([int(model.jnt_qposadr[i]) for i in j], [int(model.jnt_dofadr[i]) for i in j],
            [model.actuator(prefix + a).id for a in actuators], tool, body)


def _sensor(model: mujoco.MjModel, name: str) -> int:
    return int(model.sensor_adr[model.sensor(name).id])


class MemberModels:
    """The true (and nominal) models and data of B members, and where each member lives in
    them: ``layout`` (B, 5, n): true qpos, dof, actuator; nominal qpos, dof per joint;
    ``tools`` (B, 4): true tool id and body, nominal tool id and body; ``roots`` (B, 2):
    their root bodies; ``gear`` (B, n);
    ``sensors`` (B, 2): the addresses of the tool's position and velocity sensors in
    ``sensordata`` (-1: the tool point is measured as J_true qd)."""

    def __init__(self, *, name: str, chain: Chain, true_model: mujoco.MjModel,
                 true_data: mujoco.MjData, nominal_model: mujoco.MjModel | None,
                 nominal_data: mujoco.MjData | None, prefixes: Sequence[str],
                 place: PlacePayload, actuators: Sequence[str] | None = None,
                 tip_sensors: tuple[str, str] | None = None) -> None:
        """``actuators``: the chain's motor names, for members under ``prefixes`` in a batch
        (None: one member, the plant's own model, ``chain``'s indices). ``place``: how the
        arm edits a grasp into a compiled model; ``tip_sensors``: the names of its tool
        sensors (position, velocity), None for none."""
        self.name, self.chain, self.place = name, chain, place
        self.true_model, self.true_data = true_model, true_data
        if nominal_model is None:  # the law's closed forms: a placeholder the engine skips
            nominal_model, nominal_data = _placeholder()
            self.closed_form = True
        else:
            nominal_model.opt.disableflags |= _NOMINAL_OFF
            self.closed_form = False
        self.nominal_model, self.nominal_data = nominal_model, nominal_data
        self.prefixes = tuple(prefixes)
        lay, tools, sensors = [], [], []
        for p in prefixes:
            if actuators is None:  # one member: the plant's own chain
                tq, tv, ta = list(chain.qpos), list(chain.dof), list(chain.actuator)
                tt, tb = chain.tool_id, chain.tool_body
            else:
                tq, tv, ta, tt, tb = _rows(true_model, chain, p, actuators)
            if self.closed_form:
                nq, nv, nt, nb = [0] * chain.n, [0] * chain.n, 0, 0
            else:
                nq, nv, _, nt, nb = _rows(nominal_model, chain, p, [])
            lay.append([tq, tv, ta, nq, nv])
            tools.append([tt, tb, nt, nb])
            sensors.append([-1, -1] if tip_sensors is None else
                           [_sensor(true_model, p + s) for s in tip_sensors])
        self.layout = np.array(lay, dtype=np.int64)
        self.tools = np.array(tools, dtype=np.int64)
        #: (B, 2): the root body of each member's tool body, true and nominal (subtree_com)
        self.roots = np.array([[true_model.body_rootid[tb], nominal_model.body_rootid[nb_]]
                               for _, tb, _, nb_ in tools], dtype=np.int64)
        self.sensors = np.array(sensors, dtype=np.int64)
        self.gear = np.tile(np.asarray(chain.gear, dtype=float), (len(prefixes), 1))

    @classmethod
    def single(cls, plant: Any, nominal: Any) -> MemberModels:
        """One run: the plant's model and data, and the law's nominal model and data
        (``nominal.model``; none for a model source without one, the closed forms)."""
        nm = getattr(nominal, "model", None)
        return cls(name=plant.name, chain=plant.chain, true_model=plant.model,
                   true_data=plant.data, nominal_model=nm,
                   nominal_data=None if nm is None else nominal.data, prefixes=[""],
                   place=plant.place_payload, tip_sensors=plant.tip_sensors)

    @classmethod
    def batch(cls, plants: Sequence[Any], nominals: Sequence[Any]) -> MemberModels:
        """B members: the plants' arms (each its true parameters and payload) side by
        side in one model (``plant.side_by_side``), ``nominals[b].spec`` (its law's nominal
        MJCF, where it has one) in another. The plants are of one arm (one chain of names)."""
        p0 = plants[0]
        true_model = type(p0).side_by_side(plants)
        nominal_model = None
        if getattr(nominals[0], "spec", None) is not None:
            nominal_model = side_by_side([nm.spec for nm in nominals])
        one = p0.model
        actuators = [mujoco.mj_id2name(one, mujoco.mjtObj.mjOBJ_ACTUATOR, int(a))
                     for a in p0.chain.actuator]
        return cls(name=p0.name, chain=p0.chain, true_model=true_model,
                   true_data=mujoco.MjData(true_model), nominal_model=nominal_model,
                   nominal_data=None if nominal_model is None else mujoco.MjData(nominal_model),
                   prefixes=[f"m{b}_" for b in range(len(plants))], place=p0.place_payload,
                   actuators=actuators, tip_sensors=p0.tip_sensors)

    def reset(self, states: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
        """Every member at its (q0, qd0); the true model's forward pass."""
        m, d = self.true_model, self.true_data
        mujoco.mj_resetData(m, d)
        mujoco.mj_resetData(self.nominal_model, self.nominal_data)
        for b, (q0, qd0) in enumerate(states):
            d.qpos[self.layout[b, 0]], d.qvel[self.layout[b, 1]] = q0, qd0
        mujoco.mj_forward(m, d)

    def set_payload(self, b: int, payload: Any, *, nominal: bool) -> None:
        """Member b grasps ``payload`` (None: releases); ``nominal``: its law's MuJoCo model
        learns of it too (a closed-form model is told by the engine)."""
        p = self.prefixes[b]
        self.place(self.true_model, self.true_data, payload, p)
        if nominal and not self.closed_form:
            self.place(self.nominal_model, self.nominal_data, payload, p)


def stack_unique(arrays: list[np.ndarray | None], shape: tuple[int, ...]):
    """Stack the distinct arrays once: (stack, index per member, -1 for None). A sweep's
    members often share a reference path or a disturbance: each is held once."""
    seen: dict[bytes, int] = {}
    stack: list[np.ndarray] = []
    index: list[int] = []
    for a in arrays:
        if a is None:
            index.append(-1)
            continue
        a = np.ascontiguousarray(a, dtype=float)
        key = a.tobytes()
        if key not in seen:
            seen[key] = len(stack)
            stack.append(a)
        index.append(seen[key])
    return (np.stack(stack) if stack else np.zeros((1, *shape))), index
