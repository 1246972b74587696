"""The tool's frame on any arm (the pose task's kinematics): its orientation and rotational
Jacobian against finite differences and against Pinocchio's frame placement."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import orientation as ori
from afsmc.arm.chain import arm_source, load_arm
from afsmc.arm.estimate import arm_spec
from afsmc.arm.mjcf import exact_xml

ARMS = ["puma560", "ur5e", "three_link"]


def _state(model, chain, q):
    data = mujoco.MjData(model)
    data.qpos[chain.qpos] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return data


@pytest.mark.parametrize("name", ARMS)
def test_the_rotational_jacobian_turns_the_tool_as_the_joints_move(name):
    """omega = J_r qd: a joint step h qd turns the tool by exp(h J_r qd) to first order."""
    model, chain = load_arm(arm_source(name))
    rng = np.random.default_rng(5)
    h = 1e-6
    for _ in range(5):
        q, qd = rng.uniform(-1.0, 1.0, chain.n), rng.standard_normal(chain.n)
        R0 = chain.tool_rotation(_state(model, chain, q - h * qd))
        R1 = chain.tool_rotation(_state(model, chain, q + h * qd))
        omega = ori.log_map(R1 @ R0.T) / (2 * h)
        J_r = chain.rotational_jacobian(model, _state(model, chain, q))
        np.testing.assert_allclose(J_r @ qd, omega, atol=1e-7)


@pytest.mark.parametrize("name", ARMS)
def test_the_rotational_jacobians_rate_is_its_derivative_along_the_motion(name):
    model, chain = load_arm(arm_source(name))
    rng = np.random.default_rng(6)
    h = 1e-6
    q, qd = rng.uniform(-1.0, 1.0, chain.n), rng.standard_normal(chain.n)

    def at(qq):
        return chain.rotational_jacobian(model, _state(model, chain, qq))

    data = mujoco.MjData(model)
    data.qpos[chain.qpos], data.qvel[chain.dof] = q, qd
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(chain.rotational_jacobian_dot(model, data),
                               (at(q + h * qd) - at(q - h * qd)) / (2 * h), atol=1e-6)


@pytest.mark.parametrize("name", ["puma560", "ur5e"])
def test_pinocchio_places_the_tool_frame_where_mujoco_does(name):
    pin = pytest.importorskip("pinocchio")
    from afsmc.check.pinocchio_model import PinocchioArm

    source = arm_source(name)
    spec = arm_spec(source)
    model = spec.compile()
    _, chain = load_arm(source)
    arm = PinocchioArm.build(exact_xml(spec), chain)
    pm = arm.pin_model
    pd = pm.createData()
    rng = np.random.default_rng(7)
    offsets = []
    for _ in range(10):
        q = rng.uniform(-1.5, 1.5, chain.n)
        data = _state(model, chain, q)
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, q)
        placement = pd.oMf[arm.tool_frame]
        np.testing.assert_allclose(placement.translation, chain.tool_point(data), atol=1e-12)
        J6 = np.reshape(pin.getFrameJacobian(pm, pd, arm.tool_frame,
                                             pin.ReferenceFrame.LOCAL_WORLD_ALIGNED), (6, pm.nv))
        np.testing.assert_allclose(J6[3:], chain.rotational_jacobian(model, data), atol=1e-12)
        offsets.append(placement.rotation.T @ chain.tool_rotation(data))
    for offset in offsets:  # Pinocchio's frame is the MJCF's tool site, orientation and all
        np.testing.assert_allclose(offset, np.eye(3), atol=1e-12)
