"""The independent check of any arm: Pinocchio, built from the same MJCF, against MuJoCo.

``PinocchioArm.build(xml, model, chain)`` writes the MJCF (a log's ``model.xml``) the way
Pinocchio's parser reads it and builds the model with ``buildModelFromMJCF``; ``compare`` then
samples joint states and compares MuJoCo's M (``mj_fullM``), bias (``qfrc_bias`` less the
passive forces), tool-point Jacobian and forward dynamics (``qacc`` under a torque) with
Pinocchio's CRBA, RNEA (plus the joint damping its RNEA lacks), frame Jacobian and ABA.

What the parser cannot read, and what is done about it:
- ``<include>``: the MJCF is written from MuJoCo's spec, one flat file;
- an inertia MuJoCo derives from geoms (no ``<inertial>``; Pinocchio derives its own, which may
  differ): every body gets the inertial MuJoCo compiled, explicitly;
- numbers: the spec is written at full precision (``exact_xml``), not MuJoCo's 6 digits;
- gravity: Pinocchio's default is -9.81 z whatever the file says: MuJoCo's is copied;
- a fixed base (a body without joints under the world) loses its orientation in the parser:
  its pose is composed into its children (``_fold_fixed_bases``);
- joint friction loss (a constraint), springs (stiffness) and gravity compensation have no
  counterpart in Pinocchio's algorithms: refused with a message naming the joint or body.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from afsmc.arm.chain import Chain
from afsmc.arm.estimate import explicit_inertials
from afsmc.arm.mjcf import exact_xml
from afsmc.errors import UserError

__all__ = ["PINOCCHIO_TOLERANCE", "PinocchioArm", "PinocchioError", "pinocchio_xml"]

#: relative agreement demanded of M, bias, J and forward dynamics
PINOCCHIO_TOLERANCE = 1e-9


class PinocchioError(UserError):
    """A model the Pinocchio check cannot compare (or Pinocchio is not installed)."""


def pinocchio_xml(xml: str) -> tuple[str, mujoco.MjModel]:
    """The MJCF text as Pinocchio's parser should read it (one file, explicit inertials at full
    precision), and MuJoCo's compiled model of it."""
    spec = mujoco.MjSpec.from_string(xml)
    model = spec.compile()
    explicit_inertials(spec, model)
    _fold_fixed_bases(spec, model)
    return exact_xml(spec), model


def _compose(pos_b, quat_b, pos, quat) -> tuple[np.ndarray, np.ndarray]:
    """The pose (pos, quat) given in a frame (pos_b, quat_b), in that frame's parent."""
    rotated, q = np.zeros(3), np.zeros(4)
    mujoco.mju_rotVecQuat(rotated, np.asarray(pos, float), quat_b)
    mujoco.mju_mulQuat(q, quat_b, np.asarray(quat, float))
    return pos_b + rotated, q


def _set_pose(element, pos, quat) -> None:
    element.pos, element.quat = pos, quat
    element.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT


def _fold_fixed_bases(spec: mujoco.MjSpec, model: mujoco.MjModel) -> None:
    """Pinocchio's MJCF parser drops the orientation of a body without joints directly under
    the world (a robot's fixed base, e.g. Menagerie's UR5e): its pose is composed into its
    children, sites and geoms, and the body itself put at the world's origin (a fixed body's
    placement does not enter the dynamics)."""
    for body in spec.worldbody.bodies:
        b = model.body(body.name).id
        if model.body_jntnum[b] or (not np.any(model.body_pos[b])
                                    and np.allclose(model.body_quat[b], [1, 0, 0, 0])):
            continue
        pos_b, quat_b = model.body_pos[b].copy(), model.body_quat[b].copy()
        for child in body.bodies:
            c = model.body(child.name).id
            _set_pose(child, *_compose(pos_b, quat_b, model.body_pos[c], model.body_quat[c]))
        for site in body.sites:
            i = model.site(site.name).id
            _set_pose(site, *_compose(pos_b, quat_b, model.site_pos[i], model.site_quat[i]))
        for geom in body.geoms:
            i = model.geom(geom.name).id if geom.name else None
            if i is not None:
                _set_pose(geom, *_compose(pos_b, quat_b, model.geom_pos[i], model.geom_quat[i]))
        body.ipos, body.iquat = _compose(pos_b, quat_b, model.body_ipos[b], model.body_iquat[b])
        _set_pose(body, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))


def _refuse_unmodelled(model: mujoco.MjModel) -> None:
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        dof = model.jnt_dofadr[j]
        if model.dof_frictionloss[dof] > 0:
            raise PinocchioError(f"joint {name!r}: frictionloss is a constraint force that "
                                 "Pinocchio does not model: the check cannot compare it")
        if model.jnt_stiffness[j] > 0:
            raise PinocchioError(f"joint {name!r}: stiffness (a joint spring) is not read by "
                                 "Pinocchio's parser: the check cannot compare it")
    for b in range(model.nbody):
        if model.body_gravcomp[b] != 0:
            raise PinocchioError(f"body {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)!r}"
                                 ": gravcomp has no counterpart in Pinocchio")


@dataclass
class PinocchioArm:
    """Pinocchio's model of an MJCF arm, beside MuJoCo's (``model``) and its ``chain``."""

    pin_model: Any
    model: mujoco.MjModel
    chain: Chain
    tool_frame: int

    @classmethod
    def build(cls, xml: str, chain: Chain) -> PinocchioArm:
        try:
            import pinocchio as pin
        except ImportError:  # pragma: no cover - a declared dependency
            raise PinocchioError("the Pinocchio check needs `pip install pin`") from None
        text, model = pinocchio_xml(xml)
        _refuse_unmodelled(model)
        fd, path = tempfile.mkstemp(suffix=".xml", prefix="afsmc_pin_")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(text)
            pm = pin.buildModelFromMJCF(path)
        except Exception as exc:  # Pinocchio raises plain errors on what it cannot parse
            raise PinocchioError(f"Pinocchio cannot read the model: {exc}") from None
        finally:
            os.unlink(path)
        pm.gravity.linear = np.array(model.opt.gravity, dtype=float)
        names = tuple(pm.names[1:])
        if pm.nv != model.nv or names != chain.joints:
            raise PinocchioError(f"Pinocchio reads the joints {names}, MuJoCo drives "
                                 f"{chain.joints}: the models are not comparable")
        if not pm.existFrame(chain.tool):
            raise PinocchioError(f"tool {chain.tool!r}: Pinocchio has no frame of that name")
        return cls(pm, model, chain, pm.getFrameId(chain.tool))

    def compare(self, states: int = 200, seed: int = 0, *,
                model: mujoco.MjModel | None = None) -> dict[str, float]:
        """The largest relative residual of M, bias, J and forward dynamics over ``states``
        random joint states (q in [-pi, pi] or inside a limited joint's range, qd in [-2, 2]
        rad/s, torques of the size of the bias, within the motors' ctrlrange); MuJoCo's
        constraints (contacts, joint limits) are off for these states. ``model``: the MuJoCo
        model to compare (default: the one Pinocchio was built from; a negative control passes
        an edited one)."""
        import copy

        import pinocchio as pin

        m = copy.copy(self.model if model is None else model)
        # random states may collide or pass a joint limit: compare the smooth dynamics, with
        # MuJoCo's constraints off (the logged states of a run keep them: afsmc validate)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        pm, pd = self.pin_model, self.pin_model.createData()
        d = mujoco.MjData(m)
        rng = np.random.default_rng(seed)
        nv, ch = m.nv, self.chain
        out = {"M": 0.0, "bias": 0.0, "J": 0.0, "forward_dynamics": 0.0}
        M = np.zeros((nv, nv))
        jacp = np.zeros((3, nv))
        low, high = np.full(nv, -np.pi), np.full(nv, np.pi)
        for j in range(m.njnt):  # inside a limited joint's range: no limit force to explain
            if m.jnt_limited[j]:
                lo, hi = m.jnt_range[j]
                pad = 0.01 * (hi - lo)
                low[m.jnt_dofadr[j]], high[m.jnt_dofadr[j]] = lo + pad, hi - pad
        limit = np.where(m.actuator_ctrllimited[ch.actuator].astype(bool), np.abs(ch.gear) *
                         np.abs(m.actuator_ctrlrange[ch.actuator]).min(axis=1), np.inf)
        for _ in range(states):
            q, v = rng.uniform(low, high), rng.uniform(-2.0, 2.0, nv)
            d.qpos[:], d.qvel[:] = q, v
            d.ctrl[:] = 0.0
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, M)
            Mp = np.reshape(pin.crba(pm, pd, q), (nv, nv))
            Mp = np.triu(Mp) + np.triu(Mp, 1).T
            out["M"] = max(out["M"], np.abs(M - Mp).max() / np.abs(M).max())
            h_mj = d.qfrc_bias - d.qfrc_passive
            h_pin = pin.rnea(pm, pd, q, v, np.zeros(nv)) + pm.damping * v
            out["bias"] = max(out["bias"], np.abs(h_mj - h_pin).max() / max(np.abs(h_pin).max(),
                                                                             1.0))
            pin.computeJointJacobians(pm, pd, q)
            pin.updateFramePlacements(pm, pd)
            Jp = np.reshape(pin.getFrameJacobian(  # one joint: eigenpy returns a vector
                pm, pd, self.tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED), (6, nv))[:3]
            mujoco.mj_jac(m, d, jacp, None, ch.tool_point(d), ch.tool_body)
            out["J"] = max(out["J"], np.abs(jacp - Jp).max() / max(np.abs(Jp).max(), 1e-12))
            tau = rng.uniform(-1.0, 1.0, nv) * max(np.abs(h_pin).max(), 1.0)
            tau[ch.dof] = np.clip(tau[ch.dof], -limit, limit)  # what the motors can apply
            d.ctrl[ch.actuator] = tau[ch.dof] / ch.gear
            mujoco.mj_forward(m, d)
            qdd = pin.aba(pm, pd, q, v, tau - pm.damping * v)
            scale = max(np.abs(tau).max(), np.abs(h_pin).max(), np.abs(M).max() *
                        np.abs(d.qacc).max(), 1.0)
            out["forward_dynamics"] = max(out["forward_dynamics"],
                                          np.abs(M @ (d.qacc - qdd)).max() / scale)
        return out
