"""Reviewing a pose or pointing run: the tool and target frames in the 3D scene, the
orientations on /task, the layout's orientation plots, ``afsmc compare`` and the run figure."""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest

from afsmc import log as mcaplog
from afsmc.arm import orientation as ori
from afsmc.check.validate import validate_log
from afsmc.log import contract as S
from afsmc.log.logged_run import run_and_log
from afsmc.log.scene import viewer_messages
from afsmc.view.compare import compare_logs, format_comparison
from afsmc.view.layouts import layout_for_log, message_paths

from .helpers import shipped
from .test_scene import FrameTransforms, _rotation


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    root = tmp_path_factory.mktemp("pose_review")
    return {name: run_and_log(shipped(rel, duration=0.3), root / f"{name}.mcap")
            for name, rel in (("pose", "arms/ur5e_pose.yaml"),
                              ("pointing", "arms/ur5e_pointing.yaml"),
                              ("point", "arms/puma_circle.yaml"))}


def test_the_scene_has_the_tool_frame_at_the_tool_and_the_target_frame_at_the_target(logs):
    result = logs["pose"].result
    xml = str(result.info["model_xml"])
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    tool = model.site("tool").id
    frames = shipped("arms/ur5e_pose.yaml").trajectory  # the path's R_d, from the scenario
    from afsmc.scenario.build import make_trajectory

    path = make_trajectory(frames, 6)
    messages = viewer_messages(result, result.steps, model_xml=xml, viewer_rate=50.0)
    tfs = [(ns, FrameTransforms.FromString(b)) for ns, topic, b in messages if topic == S.TF]
    assert len(tfs) == 16  # 50 Hz over [0, 0.3] s
    for ns, msg in tfs:
        by_child = {t.child_frame_id: t for t in msg.transforms}
        k = int(np.argmin(np.abs(result.t - ns * 1e-9)))
        data.qpos[:6] = result.q[k]
        mujoco.mj_kinematics(model, data)
        for child, position, rotation in (
                (S.TOOL_FRAME, data.site_xpos[tool], data.site_xmat[tool].reshape(3, 3)),
                (S.TARGET_FRAME, result.x_des[k, :3], path.frames(result.t[k:k + 1])[0])):
            tf = by_child[child]
            assert tf.parent_frame_id == S.WORLD_FRAME
            t = tf.translation
            np.testing.assert_allclose([t.x, t.y, t.z], position, atol=1e-12)
            np.testing.assert_allclose(_rotation(tf.rotation), rotation, atol=1e-12)


def test_a_point_tasks_scene_has_no_tool_or_target_frame(logs):
    result = logs["point"].result
    messages = viewer_messages(result, result.steps, model_xml=str(result.info["model_xml"]),
                               viewer_rate=50.0)
    children = {t.child_frame_id for _, topic, b in messages if topic == S.TF
                for t in FrameTransforms.FromString(b).transforms}
    assert not children & {S.TOOL_FRAME, S.TARGET_FRAME}


@pytest.mark.parametrize("name", ["pose", "pointing"])
def test_the_log_carries_the_measured_and_desired_orientation_as_unit_quaternions(logs, name):
    logged = logs[name]
    back = mcaplog.read(logged.path).result
    for key in ("orientation", "orientation_des"):
        np.testing.assert_array_equal(back.series[key], logged.result.series[key])
        np.testing.assert_allclose(np.linalg.norm(back.series[key], axis=1), 1.0, atol=1e-12)
    # the logged error is the error between the logged orientations
    k = back.steps - 1
    R, R_d = (ori.matrix_of_quat(back.series[key][k]) for key in ("orientation",
                                                                  "orientation_des"))
    expected = ori.orientation_error(R, R_d) if name == "pose" else ori.pointing_error(
        R, R_d, np.eye(3))
    np.testing.assert_allclose(back.x[k, 3:], expected, atol=1e-9)


def test_a_point_tasks_log_has_no_orientation(logs):
    assert "orientation" not in mcaplog.read(logs["point"].path).result.series


def test_a_log_whose_tool_orientation_was_turned_fails_validation(logs, tmp_path):
    data = mcaplog.read(logs["pose"].path)
    doctored = copy.deepcopy(data)
    q = doctored.result.series["orientation"]
    q[:] = [ori.quat_of_matrix(ori.matrix_of_quat(row) @ ori.exp_map([0.0, 0.0, 1e-6]))
            for row in q]
    path = mcaplog.write(tmp_path / "turned.mcap", doctored.result,
                         scenario_yaml=data.scenario_yaml, model_xml=data.model_xml, metrics={})
    report = validate_log(path, trajectory=False)
    assert report.verdict == "FAIL" and report.value("orientation") > 1e-7


@pytest.mark.parametrize("name, turns", [("pose", ("rx", "ry", "rz")),
                                         ("pointing", ("ru", "rv")), ("point", ())])
def test_the_layout_plots_the_orientation_error_of_each_turn(logs, name, turns):
    paths = message_paths(layout_for_log(logs[name].path))
    wanted = [f"/task.e[{3 + i}]" for i in range(len(turns))]
    assert all(p in paths for p in wanted)
    assert f"/task.e[{3 + len(turns)}]" not in paths
    assert ("/task.s[3]" in paths) == bool(turns)


def test_compare_shows_the_largest_orientation_error_of_a_pose(logs):
    rows = [row for row, _ in compare_logs([logs["pose"].path, logs["point"].path])]
    assert rows[0]["max_e_o"] > 0 and "max_e_o" not in rows[1]
    assert "max|e_o| (rad)" in format_comparison(rows)


def test_the_run_figure_of_a_pose_draws_the_orientation_panel(logs, tmp_path):
    from PIL import Image

    from afsmc.view.run_figure import run_figure

    pose = Image.open(run_figure(logs["pose"].path, tmp_path / "pose.png"))
    point = Image.open(run_figure(logs["point"].path, tmp_path / "point.png"))
    assert pose.height > point.height  # a fourth panel: the orientation error
