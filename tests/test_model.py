"""MuJoCo against the analytic model, for Table 1 and other arms built through MjSpec."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import ModelIds, apply_payload, build_model, model_path
from afsmc.arm.params import TABLE1_TRUE
from afsmc.check.model_check import compare_model, sample_states


def test_the_shipped_model_file_is_the_table1_arm():
    model = mujoco.MjModel.from_xml_path(str(model_path()))
    assert model.nq == model.nv == model.nu == 2
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.timestep == 0.0005
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.8])
    assert list(model.body_mass) == [0.0, 5.0, 4.0, 0.0]
    assert np.all(model.dof_damping == 0) and np.all(model.dof_armature == 0)
    assert np.all(model.geom_contype == 0) and np.all(model.geom_conaffinity == 0)


def test_mujoco_matches_the_analytic_model_for_many_arms(arm, payload):
    deviation = compare_model(
        build_model(arm, payload=payload), arm, sample_states(100, seed=7), payload=payload
    )
    assert deviation.states == 100
    assert deviation.worst <= 1e-8, deviation


def test_a_payload_grasped_in_place_equals_one_compiled_in(payload):
    if payload is None:
        pytest.skip("nothing to grasp")
    model = build_model(TABLE1_TRUE)
    data = mujoco.MjData(model)
    data.qpos[:] = [0.3, 1.2]
    apply_payload(model, data, TABLE1_TRUE, payload)
    np.testing.assert_allclose(data.qpos, [0.3, 1.2])
    deviation = compare_model(model, TABLE1_TRUE, sample_states(50, seed=2), payload=payload)
    assert deviation.worst <= 1e-8, deviation
    apply_payload(model, data, TABLE1_TRUE, None)
    assert compare_model(model, TABLE1_TRUE, sample_states(50, seed=3)).worst <= 1e-8


def test_the_tip_sensors_read_the_tool_point_position_and_velocity(payload):
    model = build_model(TABLE1_TRUE, payload=payload)
    data = mujoco.MjData(model)
    ids = ModelIds.of(model)
    for q, qd in sample_states(20, seed=5):
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        pos = data.sensordata[ids.tip_pos_adr : ids.tip_pos_adr + 3]
        vel = data.sensordata[ids.tip_vel_adr : ids.tip_vel_adr + 3]
        np.testing.assert_allclose(
            pos[[0, 2]], kin.tip_position(q, TABLE1_TRUE, payload), atol=1e-12
        )
        np.testing.assert_allclose(
            vel[[0, 2]], kin.jacobian(q, TABLE1_TRUE, payload) @ qd, atol=1e-12
        )
        assert pos[1] == vel[1] == 0.0


def test_zero_torque_motion_conserves_the_analytic_energy():
    model = build_model(TABLE1_TRUE)
    data = mujoco.MjData(model)
    data.qpos[:] = [0.2, 1.0]
    data.qvel[:] = [0.5, -1.0]

    def energy() -> float:
        return dyn.kinetic_energy(data.qpos, data.qvel, TABLE1_TRUE) + dyn.potential_energy(
            data.qpos, TABLE1_TRUE
        )

    e0 = energy()
    drift = 0.0
    for _ in range(int(5.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
        drift = max(drift, abs(energy() - e0))
    assert abs(data.qvel).max() > 1.0  # it really moved
    assert drift / abs(e0) < 1e-6


def test_gravity_pulls_the_arm_down_in_world_z():
    model = build_model(TABLE1_TRUE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # horizontal arm at rest
    np.testing.assert_allclose(data.qfrc_bias, dyn.gravity(np.zeros(2), TABLE1_TRUE))
    assert data.qfrc_bias[0] > 0  # holding it up needs positive tau1
