"""Any arm: a serial chain of hinge and slide joints in an MJCF file, driven by torque motors.

``ArmSource`` says where an arm comes from (a shipped name or an MJCF file, its tool and its
joints); ``load_arm`` compiles it and ``Chain.of`` reads the chain from the compiled model: the
joints from the base to the tool (or those named), one ``motor`` actuator per joint, the tool
(a site or a body) and the task space: the tool position, m = 3, or m = 2 for a planar arm
(every joint a hinge about one world axis: the two coordinates of the plane, as the paper's arm
uses world x, z). A model the harness cannot drive is refused with ``ArmError``, one line that
says what and where: an actuator that is not a motor (a position servo), a floating base, a
tendon, a ball joint, a joint off the chain or without a motor.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from afsmc.arm.mjcf import model_path
from afsmc.errors import UserError

__all__ = ["SHIPPED_ARMS", "ArmError", "ArmSource", "Chain", "arm_source", "load_arm"]

#: shipped arm -> (file in models/, tool). two_link_elbow is the paper's arm (Table 1).
SHIPPED_ARMS: dict[str, tuple[str, str]] = {
    "two_link_elbow": ("two_link_elbow.xml", "tool"),
    "three_link": ("three_link.xml", "tool"),
    "puma560": ("puma560.xml", "tool"),
    "ur5e": ("ur5e.xml", "tool"),
}
_JOINT_TYPES = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge",
                int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
_JOINT_NAMES = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball"}


class ArmError(UserError):
    """An arm the harness cannot drive, or a tool or joint that is not in the model."""


@dataclass(frozen=True)
class ArmSource:
    """Where an arm comes from: ``mjcf`` (file), ``tool`` (a site or body name), ``joints``
    (None: the chain from the base to the tool); ``name`` (the shipped name or the file stem)."""

    name: str
    mjcf: Path
    tool: str
    joints: tuple[str, ...] | None = None


def arm_source(arm: str | dict) -> ArmSource:
    """A shipped arm's name, or ``{mjcf: path, tool: name, joints: [...]}``."""
    if isinstance(arm, str):
        if arm not in SHIPPED_ARMS:
            raise ArmError(f"plant.arm: unknown arm {arm!r} (shipped: {', '.join(SHIPPED_ARMS)};"
                           " or {mjcf: path, tool: name})")
        file, tool = SHIPPED_ARMS[arm]
        return ArmSource(arm, model_path(file), tool)
    path = Path(str(arm["mjcf"])).expanduser()
    if not path.is_file():
        raise ArmError(f"plant.arm.mjcf: no such file: {path}")
    joints = arm.get("joints")
    return ArmSource(path.stem, path, str(arm["tool"]),
                     None if joints is None else tuple(str(j) for j in joints))


def load_arm(source: ArmSource) -> tuple[mujoco.MjModel, Chain]:
    """Compile the source's MJCF and read its chain (refusing what cannot be driven)."""
    try:
        model = mujoco.MjModel.from_xml_path(str(source.mjcf))
    except ValueError as exc:
        raise ArmError(f"{source.mjcf}: MuJoCo cannot compile it: "
                       f"{' '.join(str(exc).split())}") from None
    return model, Chain.of(model, source.tool, source.joints, where=str(source.mjcf))


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or f"#{i}"


@dataclass(frozen=True)
class Chain:
    """The driven joints of a compiled model and its tool, resolved to indices once.

    ``qpos``, ``dof``: addresses of the chain's joints (n); ``actuator``, ``gear``: its motor
    per joint; ``tool_kind`` "site" or "body", ``tool_id``; ``axes``: the world coordinates of
    the task space (0, 1, 2), or two of them for a planar arm."""

    joints: tuple[str, ...]
    qpos: np.ndarray
    dof: np.ndarray
    actuator: np.ndarray
    gear: np.ndarray
    tool: str
    tool_kind: Literal["site", "body"]
    tool_id: int
    tool_body: int
    axes: tuple[int, ...]

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def m(self) -> int:
        return len(self.axes)

    @classmethod
    def of(cls, model: mujoco.MjModel, tool: str, joints: tuple[str, ...] | None = None,
           *, where: str = "model", data: mujoco.MjData | None = None) -> Chain:
        """The driven chain of ``model`` to ``tool``; ``data``: a data of the model to run
        its kinematics at q0 in (an ``MjData`` costs more to allocate than the rest)."""
        _refuse(model, where)
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tool)
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tool)
        if site >= 0:
            kind: Literal["site", "body"] = "site"
            tool_id, tool_body = site, int(model.site_bodyid[site])
        elif body >= 0:
            kind, tool_id, tool_body = "body", body, body
        else:
            raise ArmError(f"{where}: tool {tool!r} is neither a site nor a body of the model")
        path = _chain_joints(model, tool_body)
        if joints is None:
            ids = path
        else:
            ids = []
            for name in joints:
                j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
                if j < 0:
                    raise ArmError(f"{where}: joints: no joint named {name!r}")
                if j not in path:
                    raise ArmError(f"{where}: joints: {name!r} is not on the chain from the "
                                   f"base to the tool {tool!r}")
                ids.append(j)
        if not ids:
            raise ArmError(f"{where}: no joint between the base and the tool {tool!r}")
        for j in range(model.njnt):
            if j not in ids:
                raise ArmError(f"{where}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} "
                               f"is not on the driven chain to the tool {tool!r}: name it in "
                               "joints or remove it")
        motors = _motors(model, ids, where)
        names = tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ids)
        return cls(joints=names, qpos=np.array([model.jnt_qposadr[j] for j in ids]),
                   dof=np.array([model.jnt_dofadr[j] for j in ids]),
                   actuator=np.array([a for a, _ in motors]),
                   gear=np.array([g for _, g in motors]), tool=tool, tool_kind=kind,
                   tool_id=tool_id, tool_body=tool_body, axes=_task_axes(model, ids, data))

    # ------------------------------------------------------------------ kinematics
    def tool_position(self, data: mujoco.MjData) -> np.ndarray:
        """The tool point in the task space (m), shape (m,), after ``mj_kinematics``."""
        x = data.site_xpos[self.tool_id] if self.tool_kind == "site" else data.xpos[self.tool_id]
        return x[list(self.axes)].copy()

    def tool_point(self, data: mujoco.MjData) -> np.ndarray:
        """The tool point in world coordinates (m), shape (3,)."""
        x = data.site_xpos[self.tool_id] if self.tool_kind == "site" else data.xpos[self.tool_id]
        return np.array(x)

    def jacobian(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """The tool point's Jacobian in the task space, shape (m, n) (m/rad), after
        ``mj_kinematics`` and ``mj_comPos``."""
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, jacp, None, self.tool_point(data), self.tool_body)
        return jacp[np.ix_(np.array(self.axes), self.dof)]

    def jacobian_dot(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """d/dt of ``jacobian``, shape (m, n), after ``mj_forward`` (it needs cvel)."""
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jacDot(model, data, jacp, None, self.tool_point(data), self.tool_body)
        return jacp[np.ix_(np.array(self.axes), self.dof)]

    # ------------------------------------------------------------------ the tool's frame
    def tool_rotation(self, data: mujoco.MjData) -> np.ndarray:
        """The tool frame's orientation R (tool to world), shape (3, 3), after
        ``mj_kinematics`` (a body tool: the body's frame)."""
        xmat = data.site_xmat[self.tool_id] if self.tool_kind == "site" else \
            data.xmat[self.tool_id]
        return np.array(xmat).reshape(3, 3)

    def rotational_jacobian(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """J_r with omega = J_r qd, the tool's world angular velocity, shape (3, n) (1/1),
        after ``mj_kinematics`` and ``mj_comPos``."""
        jacr = np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, None, jacr, self.tool_point(data), self.tool_body)
        return jacr[:, self.dof]

    def rotational_jacobian_dot(self, model: mujoco.MjModel, data: mujoco.MjData
                                ) -> np.ndarray:
        """d/dt of ``rotational_jacobian``, shape (3, n), after ``mj_forward``."""
        jacr = np.zeros((3, model.nv))
        mujoco.mj_jacDot(model, data, None, jacr, self.tool_point(data), self.tool_body)
        return jacr[:, self.dof]


def _refuse(model: mujoco.MjModel, where: str) -> None:
    """Refuse what the task-space laws cannot drive: tendons, free or ball joints."""
    if model.ntendon:
        raise ArmError(f"{where}: tendon {_name(model, mujoco.mjtObj.mjOBJ_TENDON, 0)!r}: "
                       "a tendon-driven arm is not supported (joints and motors only)")
    for j in range(model.njnt):
        kind = int(model.jnt_type[j])
        name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        body = _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.jnt_bodyid[j]))
        if kind == int(mujoco.mjtJoint.mjJNT_FREE):
            raise ArmError(f"{where}: joint {name!r} of body {body!r} is a free joint: a "
                           "floating base is not supported (fix the base to the world)")
        if kind not in _JOINT_TYPES:
            raise ArmError(f"{where}: joint {name!r} of body {body!r} is a "
                           f"{_JOINT_NAMES.get(kind, str(kind))} joint: only hinge and slide "
                           "joints are supported")


def _chain_joints(model: mujoco.MjModel, body: int) -> list[int]:
    """The joints from the world to ``body``, base first."""
    out: list[int] = []
    while body > 0:
        start, count = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        out[:0] = list(range(start, start + count))
        body = int(model.body_parentid[body])
    return out


def _motors(model: mujoco.MjModel, joints: list[int], where: str) -> list[tuple[int, float]]:
    """(actuator, gear) of each joint: a motor (no dynamics, fixed gain, no bias) on it."""
    found: dict[int, tuple[int, float]] = {}
    for a in range(model.nu):
        name = _name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ArmError(f"{where}: actuator {name!r} does not act on a joint "
                           "(transmission through a tendon, site or body): use motors on joints")
        servo = (model.actuator_biastype[a] != mujoco.mjtBias.mjBIAS_NONE
                 or model.actuator_dyntype[a] != mujoco.mjtDyn.mjDYN_NONE
                 or model.actuator_gaintype[a] != mujoco.mjtGain.mjGAIN_FIXED)
        j = int(model.actuator_trnid[a, 0])
        joint = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        if servo:
            raise ArmError(f"{where}: actuator {name!r} on joint {joint!r} is not a torque "
                           "motor (a position/velocity servo or actuator dynamics): replace it "
                           f'by <motor joint="{joint}"/>')
        if j in found:
            raise ArmError(f"{where}: joint {joint!r} has two actuators")
        found[j] = (a, float(model.actuator_gear[a, 0]))
    for j in joints:
        if j not in found:
            raise ArmError(f"{where}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} has "
                           "no motor actuator")
    return [found[j] for j in joints]


def _task_axes(model: mujoco.MjModel, joints: list[int],
               data: mujoco.MjData | None = None) -> tuple[int, ...]:
    """(0, 2) etc. for a planar arm (every joint a hinge about one world axis e_k, at q0),
    else (0, 1, 2)."""
    if data is None:
        data = mujoco.MjData(model)
    else:
        data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    axes = []
    for j in joints:
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            return (0, 1, 2)
        axes.append(np.abs(data.xaxis[j]))
    k = int(np.argmax(axes[0]))
    if all(abs(a[k] - 1.0) < 1e-12 for a in axes):
        return tuple(i for i in range(3) if i != k)
    return (0, 1, 2)
