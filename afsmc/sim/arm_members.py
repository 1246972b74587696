"""The MuJoCo models the compiled arm engine steps: the true and nominal arms of B members.

``MemberModels.single(plant, nominal)`` is one run on the plant's own model and the
controller's own nominal model (what the readable loop uses). ``MemberModels.batch`` attaches
B copies of an arm's MJCF side by side into one true model (each member's own payload) and B
copies of the nominal MJCF into one nominal model (each member's own mis-estimation): each
member keeps its bodies, joints and motors under the prefix ``m<b>_``, and MuJoCo integrates
every tree on its own, so a member's numbers are those of the same arm alone (tests/
test_arm_engine.py holds them equal, bit for bit). Contacts must be off in the arm's model
(``batchable`` says why not otherwise): members side by side must never touch.

The nominal models have contacts and constraints disabled: neither enters M, the bias
(``qfrc_bias``) or the Jacobians that the controller reads, and the engine skips their cost.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from afsmc.arm.chain import Chain
from afsmc.arm.estimate import Payload3, place_payload
from afsmc.arm.task_model import NominalArm

__all__ = ["MemberModels", "batchable"]

_NO_CONTACT = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
_NOMINAL_OFF = _NO_CONTACT | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)


def batchable(model: mujoco.MjModel) -> str | None:
    """Why copies of this arm cannot share one model (None: they can)."""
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


class MemberModels:
    """The true and nominal models and data of B members, and where each member lives in them:
    ``layout`` (B, 5, n): true qpos, dof, actuator; nominal qpos, dof per joint; ``tools``
    (B, 4): true tool id and body, nominal tool id and body; ``gear`` (B, n)."""

    def __init__(self, *, name: str, chain: Chain, true_model: mujoco.MjModel,
                 true_data: mujoco.MjData, nominal_model: mujoco.MjModel,
                 nominal_data: mujoco.MjData, prefixes: Sequence[str],
                 actuators: Sequence[str] | None = None) -> None:
        """``actuators``: the chain's motor names, for members under ``prefixes`` in a batch
        (None: one member, the plant's own model, ``chain``'s indices)."""
        self.name, self.chain = name, chain
        self.true_model, self.true_data = true_model, true_data
        self.nominal_model, self.nominal_data = nominal_model, nominal_data
        nominal_model.opt.disableflags |= _NOMINAL_OFF
        self.prefixes = tuple(prefixes)
        lay, tools = [], []
        for p in prefixes:
            if actuators is None:  # one member: the plant's own chain
                tq, tv, ta = list(chain.qpos), list(chain.dof), list(chain.actuator)
                tt, tb = chain.tool_id, chain.tool_body
                nq, nv, _, nt, nb = _rows(nominal_model, chain, p, [])
            else:
                tq, tv, ta, tt, tb = _rows(true_model, chain, p, actuators)
                nq, nv, _, nt, nb = _rows(nominal_model, chain, p, [])
            lay.append([tq, tv, ta, nq, nv])
            tools.append([tt, tb, nt, nb])
        self.layout = np.array(lay, dtype=np.int64)
        self.tools = np.array(tools, dtype=np.int64)
        self.gear = np.tile(np.asarray(chain.gear, dtype=float), (len(prefixes), 1))

    @classmethod
    def single(cls, *, name: str, chain: Chain, true_model: mujoco.MjModel,
               true_data: mujoco.MjData, nominal: NominalArm) -> MemberModels:
        """One run: the plant's model and data, the controller's nominal model and data."""
        return cls(name=name, chain=chain, true_model=true_model, true_data=true_data,
                   nominal_model=nominal.model, nominal_data=nominal.data, prefixes=[""])

    @classmethod
    def batch(cls, *, name: str, chain: Chain, true_specs: Sequence[mujoco.MjSpec],
              nominal_specs: Sequence[mujoco.MjSpec]) -> MemberModels:
        """B members: ``true_specs[b]`` (the arm with member b's payload) side by side in one
        model, ``nominal_specs[b]`` (its controller's model) in another. ``chain``: the
        chain of one member's model alone (joint, tool and actuator names)."""
        true_model, nominal_model = _side_by_side(true_specs), _side_by_side(nominal_specs)
        one = true_specs[0].copy().compile()
        actuators = [mujoco.mj_id2name(one, mujoco.mjtObj.mjOBJ_ACTUATOR, int(a))
                     for a in chain.actuator]
        return cls(name=name, chain=chain, true_model=true_model,
                   true_data=mujoco.MjData(true_model), nominal_model=nominal_model,
                   nominal_data=mujoco.MjData(nominal_model),
                   prefixes=[f"m{b}_" for b in range(len(true_specs))], actuators=actuators)

    def reset(self, states: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
        """Every member at its (q0, qd0); the true model's forward pass."""
        m, d = self.true_model, self.true_data
        mujoco.mj_resetData(m, d)
        mujoco.mj_resetData(self.nominal_model, self.nominal_data)
        for b, (q0, qd0) in enumerate(states):
            d.qpos[self.layout[b, 0]], d.qvel[self.layout[b, 1]] = q0, qd0
        mujoco.mj_forward(m, d)

    def set_payload(self, b: int, payload: Payload3 | None, *, nominal: bool) -> None:
        """Member b grasps ``payload`` (None: releases); ``nominal``: its controller's model
        learns of it too."""
        tool, p = self.chain.tool, self.prefixes[b]
        place_payload(self.true_model, self.true_data, tool, payload, prefix=p)
        if nominal:
            place_payload(self.nominal_model, self.nominal_data, tool, payload, prefix=p)


def _side_by_side(specs: Sequence[mujoco.MjSpec]) -> mujoco.MjModel:
    first = specs[0]
    parent = mujoco.MjSpec()
    parent.option.timestep = first.option.timestep
    parent.option.integrator = first.option.integrator
    parent.option.gravity = first.option.gravity
    parent.option.disableflags = first.option.disableflags
    parent.option.enableflags = first.option.enableflags
    parent.compiler.degree = first.compiler.degree
    for b, spec in enumerate(specs):
        child = spec.copy()
        for light in list(child.lights):
            child.delete(light)
        parent.attach(child, prefix=f"m{b}_", frame=parent.worldbody.add_frame())
    return parent.compile()
