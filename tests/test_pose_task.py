"""The pose task (m = 6): the tool point and the tool's orientation tracked together on a
6-joint arm, its nominal model, its refusals and its log's validation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import orientation as ori
from afsmc.check.validate import validate_log
from afsmc.errors import UserError
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import build, run
from tests.helpers import doctored_log, scale_torques, shipped

POSE = "arms/ur5e_pose.yaml"


@pytest.fixture(scope="module")
def pose_run():
    return run(shipped(POSE))


def test_the_ur5e_tracks_the_circle_and_the_turning_orientation_after_the_transient(pose_run):
    r = pose_run
    assert r.status == "ok" and r.e.shape[1] == 6
    late = r.t >= 2.0
    assert np.linalg.norm(r.e[late, :3], axis=1).max() < 1e-3  # m
    assert np.linalg.norm(r.e[late, 3:], axis=1).max() < 1e-2  # rad
    # the slerp turned the tool a quarter turn about the vertical between t = 1 s and 3 s
    model, data = _true_model(r)
    R0, R1 = (_tool_rotation(model, data, r.q[k]) for k in (0, r.steps - 1))
    np.testing.assert_allclose(ori.log_map(R1 @ R0.T), [0.0, 0.0, np.pi / 2], atol=0.3)


def _true_model(r):
    model = mujoco.MjModel.from_xml_string(r.info["model_xml"])
    return model, mujoco.MjData(model)


def _tool_rotation(model, data, q):
    data.qpos[:len(q)] = q
    mujoco.mj_kinematics(model, data)
    return data.site_xmat[model.site("tool").id].reshape(3, 3).copy()


def test_the_pose_tasks_nominal_model_stacks_the_rotational_jacobian_under_the_point():
    setup = build(shipped(POSE, duration=0.01))
    nominal, q = setup.controller.nominal, setup.q0
    tm = nominal.at(q, np.zeros_like(q))
    ch, m, d = nominal.chain, nominal.model, nominal.data
    np.testing.assert_allclose(tm.J[:3], ch.jacobian(m, d), atol=1e-15)
    np.testing.assert_allclose(tm.J[3:], ch.rotational_jacobian(m, d), atol=1e-15)
    np.testing.assert_allclose(tm.M_x, tm.M_x.T, atol=1e-9)
    assert np.linalg.eigvalsh(tm.M_x).min() > -1e-9  # positive semi-definite, regularised
    # on the directions it keeps, M_x inverts J M^-1 J^T (the truncated pseudo-inverse:
    # M_x A M_x = M_x, where A M_x A = A would need every direction kept)
    A = tm.J @ np.linalg.solve(tm.M, tm.J.T)
    np.testing.assert_allclose(tm.M_x @ A @ tm.M_x, tm.M_x, atol=1e-9 * np.abs(tm.M_x).max())


@pytest.mark.parametrize("changes, needle", [
    ({"task": "position"}, "trajectory.orientation: give it with task: pose"),
    ({"trajectory.orientation": None}, "task: a pose or a pointed axis needs trajectory.orie"),
])
def test_a_pose_and_an_orientation_come_together(changes, needle):
    with pytest.raises(UserError, match=needle):
        shipped(POSE, **changes)


def test_the_paper_arm_refuses_a_pose():
    with pytest.raises(UserError, match="task: pose: the paper's arm"):
        shipped("paper/step1_smc.yaml", task="pose", **{"trajectory.orientation": {
            "type": "fixed", "rotation": {"rpy": [0, 0, 0]}}})


@pytest.mark.parametrize("relative", [POSE, "arms/puma_pose.yaml"])
def test_the_compiled_engine_runs_a_pose_as_the_readable_loop_does(relative):
    scn = shipped(relative, duration=0.5)
    fast, slow = run(scn, engine="compiled"), run(scn, engine="readable")
    assert (fast.info["arm_engine"], slow.info["arm_engine"]) == ("compiled", "readable")
    assert (fast.status, fast.steps) == (slow.status, slow.steps) == ("ok", 1001)
    for key, tol in (("q", 1e-12), ("x", 1e-12), ("s", 1e-10), ("tau", 1e-9), ("F", 1e-9),
                     ("orientation", 1e-12), ("orientation_des", 0.0)):
        assert np.abs(fast.series[key] - slow.series[key]).max() <= tol, key


def test_the_compiled_orientation_error_is_the_log_map_near_pi_too():
    from afsmc.sim.chain_jacobian import orientation_error_into

    rng = np.random.default_rng(11)
    for angle in (0.0, 1e-9, 0.5, 3.0, np.pi - 1e-7, np.pi):
        axis = rng.standard_normal(3)
        R_d = ori.exp_map(rng.standard_normal(3))
        R = ori.exp_map(angle * axis / np.linalg.norm(axis)) @ R_d
        out = np.zeros((1, 6))
        orientation_error_into((R.reshape(1, 9), 0), R_d.reshape(1, 9), 0, (out, 0), 3)
        np.testing.assert_allclose(out[0, 3:], ori.orientation_error(R, R_d), atol=1e-9)


@pytest.mark.parametrize("relative", [POSE, "arms/ur5e_pointing.yaml"])
def test_a_pose_or_pointing_log_validates_and_its_torques_scaled_by_one_percent_fail(
        relative, tmp_path):
    logged = run_and_log(shipped(relative, duration=0.3), tmp_path / "task.mcap")
    report = validate_log(logged.path)
    assert report.verdict == "ok", report.table()
    assert report.value("orientation") < 1e-10
    path = doctored_log(logged.path, tmp_path / "doctored.mcap", scale_torques)
    assert validate_log(path, trajectory=False).verdict == "FAIL"


def test_a_laws_default_force_gains_are_scaled_on_a_pose_by_the_effective_inertia_of_each_axis():
    from afsmc.scenario.build import pose_defaults
    from afsmc.scenario.files import read_yaml, scenario_from_dict
    from afsmc.scenario.shipped import scenario_path

    raw = read_yaml(scenario_path(POSE))
    raw["controller"] = {"type": "smc36", "lambda": 30, "K": [10.0] * 6}  # K per axis, beta not
    scn = scenario_from_dict(raw)
    setup = build(scn)
    tm = setup.controller.nominal.at(setup.q0, np.zeros(6))
    # the force per unit acceleration along each axis, the others free
    effective = 1.0 / np.diag(tm.J @ np.linalg.solve(tm.M, tm.J.T))
    ratio = effective / effective[:3].mean()
    law = setup.controller
    np.testing.assert_allclose(law.K, 10.0)  # what the scenario gives per axis stays
    np.testing.assert_allclose(np.diag(law.beta), 80.0 * ratio, rtol=1e-12)  # N s/m default
    assert np.mean(np.diag(law.beta)[:3]) == pytest.approx(80.0)  # on average the point's
    assert np.diag(law.beta)[3:].max() < 1.0  # a wrist's turns: a small part of it
    assert pose_defaults(scn.controller, law.nominal, setup.q0).lam == scn.controller.lam
    raw["controller"] = {"type": "smc36", "lambda": 30, "K": 10.0}  # one number for every axis
    law = build(scenario_from_dict(raw)).controller
    np.testing.assert_allclose(law.K, 10.0 * ratio, rtol=1e-12)  # means the point's: scaled


@pytest.mark.parametrize("law", ["smc36", "afsmc80", "shahnazi", "osc"])
def test_a_law_with_its_defaults_runs_both_pose_scenarios_to_the_end(law):
    from afsmc.scenario.files import read_yaml, scenario_from_dict
    from afsmc.scenario.shipped import scenario_path

    for relative in (POSE, "arms/puma_pose.yaml"):
        raw = read_yaml(scenario_path(relative))
        raw["controller"] = {"type": law, "lambda": 30}
        result = run(scenario_from_dict(raw))
        assert result.status == "ok", (relative, result.message)
        late = result.t >= 2.0
        assert np.linalg.norm(result.e[late, :3], axis=1).max() < 0.05  # m


def test_robosuites_panda_tracks_the_docs_pose_path_and_its_log_validates(tmp_path):
    """docs/examples/panda_pose.yaml on robosuite's Panda (7 joints, torque motors): the
    seventh joint is the null space; skipped where robosuite is not installed."""
    import importlib.util
    from pathlib import Path

    from afsmc.scenario.files import read_yaml, scenario_from_dict

    found = importlib.util.find_spec("robosuite")
    if found is None or found.origin is None:
        pytest.skip("robosuite is not installed (pip install robosuite): it ships the Panda")
    robot = Path(found.origin).parent / "models/assets/robots/panda/robot.xml"
    raw = read_yaml(Path(__file__).parents[1] / "docs/examples/panda_pose.yaml")
    raw["plant"]["arm"]["mjcf"] = str(robot)
    raw["duration"] = 2.5
    logged = run_and_log(scenario_from_dict(raw), tmp_path / "panda_pose.mcap")
    r = logged.result
    assert r.status == "ok" and r.e.shape[1] == 6 and r.q.shape[1] == 7
    late = r.t >= 1.5
    assert np.linalg.norm(r.e[late, :3], axis=1).max() < 1e-3  # m
    assert np.linalg.norm(r.e[late, 3:], axis=1).max() < 1e-2  # rad
    assert validate_log(logged.path).verdict == "ok"
