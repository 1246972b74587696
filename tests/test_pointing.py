"""The partial task (m = 5): the tool point and the direction of one tool axis, its roll left
free; its error against closed forms and finite differences, its Jacobian rows, the compiled
engine against the readable loop, and its log's validation."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm import orientation as ori
from afsmc.errors import UserError
from afsmc.scenario.build import build, run
from tests.helpers import shipped

POINTING = "arms/ur5e_pointing.yaml"


def _rx(angle: float) -> np.ndarray:
    return ori.exp_map(np.array([angle, 0.0, 0.0]))


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 0, 0), (0, 1, 0), (0.3, -0.5, 0.8)])
def test_the_axis_frame_is_a_right_handed_basis_with_the_axis_third(axis):
    Q = ori.axis_frame(axis)
    np.testing.assert_allclose(Q.T @ Q, np.eye(3), atol=1e-15)
    assert np.linalg.det(Q) == pytest.approx(1.0)
    np.testing.assert_allclose(Q[:, 2], np.asarray(axis) / np.linalg.norm(axis), atol=1e-15)


def test_the_tool_z_axis_keeps_the_tools_own_frame():
    np.testing.assert_array_equal(ori.axis_frame((0, 0, 2)), np.eye(3))


@pytest.mark.parametrize("angle", [1e-9, 0.3, 1.5, 2.9])
def test_a_tilt_about_the_tools_x_axis_is_an_error_of_that_angle_on_u(angle):
    # R_d = I, the tool turned by angle about x: its z axis tilted by exactly that angle
    e = ori.pointing_error(_rx(angle), np.eye(3), np.eye(3))
    np.testing.assert_allclose(e, [angle, 0.0], atol=1e-15)


def test_a_roll_about_the_pointed_axis_is_no_error():
    rng = np.random.default_rng(3)
    Q = ori.axis_frame(rng.standard_normal(3))
    R_d = ori.exp_map(rng.standard_normal(3))
    for roll in (0.4, 2.0, -3.0):
        R = R_d @ ori.exp_map(roll * Q[:, 2])  # turned about its own axis
        np.testing.assert_allclose(ori.pointing_error(R, R_d, Q), 0.0, atol=1e-12)
        omega = R @ Q[:, 2] * 1.7  # spinning about the axis: no task velocity
        np.testing.assert_allclose(ori.pointing_rows(R, R_d, Q) @ omega, 0.0, atol=1e-12)


def test_a_tilted_tools_roll_about_its_own_axis_leaves_the_error_and_is_no_task_velocity():
    # the coordinates are the target's: they do not turn with the free roll
    rng = np.random.default_rng(4)
    Q = ori.axis_frame(rng.standard_normal(3))
    R_d = ori.exp_map(rng.standard_normal(3))
    R = R_d @ ori.exp_map(0.4 * Q[:, 0] - 0.3 * Q[:, 1])
    e = ori.pointing_error(R, R_d, Q)
    assert np.linalg.norm(e) == pytest.approx(0.5)
    for roll in (0.7, -2.5):
        R_rolled = R @ ori.exp_map(roll * Q[:, 2])
        np.testing.assert_allclose(ori.pointing_error(R_rolled, R_d, Q), e, atol=1e-12)
        u = R_rolled @ Q[:, 2]
        np.testing.assert_allclose(ori.pointing_rows(R_rolled, R_d, Q) @ u, 0.0, atol=1e-12)


def test_the_error_is_the_log_maps_turn_across_the_axis_seen_from_the_target():
    rng = np.random.default_rng(5)
    Q = ori.axis_frame(rng.standard_normal(3))
    R_d = ori.exp_map(rng.standard_normal(3))
    for _ in range(5):
        across = Q @ np.array([*rng.uniform(-1.2, 1.2, 2), 0.0])  # a turn across the axis
        R = R_d @ ori.exp_map(across)  # in the target's own frame
        A_d = R_d @ Q
        np.testing.assert_allclose(ori.pointing_error(R, R_d, Q),
                                   (A_d.T @ ori.orientation_error(R, R_d))[:2], atol=1e-12)


def test_the_errors_rate_at_zero_is_the_angular_velocity_across_the_axis():
    rng = np.random.default_rng(9)
    Q = ori.axis_frame(rng.standard_normal(3))
    R_d = ori.exp_map(rng.standard_normal(3))
    omega = rng.standard_normal(3)
    h = 1e-6
    fd = (ori.pointing_error(ori.exp_map(h * omega) @ R_d, R_d, Q)
          - ori.pointing_error(ori.exp_map(-h * omega) @ R_d, R_d, Q)) / (2 * h)
    np.testing.assert_allclose(fd, ori.pointing_rows(R_d, R_d, Q) @ omega, atol=1e-8)


def test_the_nominal_models_last_rows_move_the_error_as_finite_differences_do():
    setup = build(shipped(POINTING, duration=0.01))
    nominal, q = setup.controller.nominal, setup.q0
    assert nominal.m == 5
    rng = np.random.default_rng(2)
    qd = rng.standard_normal(6)
    R_d = nominal.tool_frame(q, qd)[0] @ ori.exp_map([0.0, 0.0, 0.8])  # the target where the
    nominal.set_target(R_d)  # tool points now, rolled: e_p = 0
    tm = nominal.at(q, qd)
    h = 1e-6
    e = [ori.pointing_error(nominal.tool_frame(q + s * h * qd, qd)[0], R_d, nominal.axis_frame)
         for s in (1, -1)]
    np.testing.assert_allclose((e[0] - e[1]) / (2 * h), tm.J[3:] @ qd, atol=1e-7)
    assert tm.J.shape == (5, 6) and tm.N_T.shape == (6, 6)
    # the null space's one direction turns the tool about its pointed axis, nothing else
    null = np.linalg.svd(tm.J)[2][-1]
    R, omega = nominal.tool_frame(q, null)
    np.testing.assert_allclose(np.cross(omega, R @ nominal.axis_frame[:, 2]), 0.0, atol=1e-9)


def test_the_ur5e_points_its_tool_down_and_tilts_it_after_the_transient():
    r = run(shipped(POINTING))
    assert r.status == "ok" and r.e.shape[1] == 5
    late = r.t >= 2.0
    assert np.linalg.norm(r.e[late, :3], axis=1).max() < 2e-3  # m
    assert np.linalg.norm(r.e[late, 3:], axis=1).max() < 2e-2  # rad


def test_the_compiled_engine_runs_the_pointing_task_as_the_readable_loop_does():
    scn = shipped(POINTING, duration=0.5)
    fast, slow = run(scn, engine="compiled"), run(scn, engine="readable")
    assert (fast.info["arm_engine"], slow.info["arm_engine"]) == ("compiled", "readable")
    assert (fast.status, fast.steps) == (slow.status, slow.steps) == ("ok", 1001)
    for key, tol in (("q", 1e-12), ("x", 1e-12), ("s", 1e-10), ("tau", 1e-9), ("F", 1e-9),
                     ("orientation", 1e-12), ("orientation_des", 0.0),
                     ("tau_ext", 1e-9)):
        assert np.abs(fast.series[key] - slow.series[key]).max() <= tol, key


def test_the_compiled_pointing_error_and_rows_are_the_readable_ones():
    from afsmc.sim.chain_jacobian import pointing_error_into, pointing_frame_into

    rng = np.random.default_rng(13)
    for angle in (0.0, 1e-9, 0.5, 2.0, np.pi - 1e-3):
        Q = ori.axis_frame(rng.standard_normal(3))
        R_d = ori.exp_map(rng.standard_normal(3))
        R = R_d @ ori.exp_map(angle * Q[:, 0] + 0.3 * Q[:, 2])
        out, turn = np.zeros((1, 5)), np.zeros((2, 3))
        pointing_error_into((R.reshape(1, 9), 0), (R_d.reshape(1, 9), 0), (Q.reshape(1, 9), 0),
                            (out, 0), 3)
        np.testing.assert_allclose(out[0, 3:], ori.pointing_error(R, R_d, Q), atol=1e-12)
        pointing_frame_into((R.reshape(1, 9), 0), (R_d.reshape(1, 9), 0), (Q.reshape(1, 9), 0),
                            turn)
        np.testing.assert_allclose(turn, ori.pointing_rows(R, R_d, Q), atol=1e-15)


@pytest.mark.parametrize("task, needle", [
    ({"position": True, "axis": [0, 0, 0]}, "task.axis: must not be zero"),
    ({"position": False, "axis": [0, 0, 1]}, "task.position"),
    ({"axis": [0, 0, 1], "roll": 0}, "task.roll"),
])
def test_a_malformed_partial_task_is_refused_naming_its_field(task, needle):
    with pytest.raises(UserError, match=needle):
        shipped(POINTING, task=task)


def test_the_paper_arm_refuses_a_pointed_axis():
    with pytest.raises(UserError, match="task: pointing: the paper's arm"):
        shipped("paper/step1_smc.yaml", task={"position": True, "axis": [0, 0, 1]},
                **{"trajectory.orientation": {"type": "fixed", "rotation": {"rpy": [0, 0, 0]}}})
