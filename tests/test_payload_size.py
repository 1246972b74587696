"""A payload with a size: a solid box held in the tool frame, whose rotational inertia the arm
feels once the tool turns (a pose task), in MuJoCo, in the nominal model and in the log's
validation against Pinocchio."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm.estimate import Payload3
from afsmc.check.validate import validate_log
from afsmc.errors import UserError
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import build
from tests.helpers import shipped

POSE = "arms/ur5e_pose.yaml"
BOX = {"mass": 1.5, "offset": [0.0, 0.0, 0.05], "size": [0.3, 0.1, 0.05]}


def test_a_boxs_inertia_is_the_solid_box_formula_along_the_tool_axes():
    box = Payload3(1.2, size=(0.3, 0.2, 0.1))
    np.testing.assert_allclose(box.inertia(), 0.1 * np.array([0.05, 0.1, 0.13]), rtol=1e-12)
    assert np.all(Payload3(1.2).inertia() < 1e-8)  # a point: no rotational inertia
    assert "0.3 x 0.2 x 0.1 m box" in box.describe()


def _mass_matrix(plant, q):
    m, d = plant.model, mujoco.MjData(plant.model)
    d.qpos[plant.chain.qpos] = q
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return M[np.ix_(plant.chain.dof, plant.chain.dof)], d


def test_the_true_mass_matrix_gains_the_boxs_rotational_inertia_seen_through_the_tool():
    point = build(shipped(POSE, duration=0.01, **{"plant.payload": {**BOX, "size": None}}))
    box = build(shipped(POSE, duration=0.01, **{"plant.payload": BOX}))
    q = box.q0 + 0.1
    (M_point, d), (M_box, _) = _mass_matrix(point.plant, q), _mass_matrix(box.plant, q)
    ch = box.plant.chain
    J_r = ch.rotational_jacobian(box.plant.model, d)
    R = ch.tool_rotation(d)
    turn = Payload3(1.5, size=(0.3, 0.1, 0.05)).inertia() - Payload3(1.5).inertia()
    I_world = R @ np.diag(turn) @ R.T
    # same mass at the same point: the matrices differ by the box's turn alone
    np.testing.assert_allclose(M_box - M_point, J_r.T @ I_world @ J_r, atol=1e-12)


def test_the_nominal_model_holds_the_box_it_is_told_of():
    setup = build(shipped(POSE, duration=0.01, **{"nominal.payload": BOX}))
    nominal = setup.controller.nominal
    body = nominal.model.body("afsmc_payload").id
    np.testing.assert_allclose(nominal.model.body_inertia[body],
                               Payload3(1.5, size=(0.3, 0.1, 0.05)).inertia(), rtol=1e-12)


def test_a_pose_run_holding_a_box_validates_against_pinocchio(tmp_path):
    logged = run_and_log(shipped(POSE, duration=0.3, **{"plant.payload": BOX}),
                         tmp_path / "box.mcap")
    assert logged.result.status == "ok"
    report = validate_log(logged.path)
    assert report.verdict == "ok", report.table()


def test_the_paper_arm_refuses_a_payload_with_a_size():
    with pytest.raises(UserError, match=r"plant.payload.size: the paper's arm holds a point"):
        build(shipped("paper/step1_smc.yaml",
                      **{"plant.payload": {"mass": 1.0, "size": [0.1, 0.1, 0.1]}}))
