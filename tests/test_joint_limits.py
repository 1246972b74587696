"""Joint ranges from the MJCF: a path whose inverse kinematics leaves one is refused before
the run, naming the joint and the time."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm.mjcf import models_dir
from afsmc.errors import UserError
from afsmc.scenario.build import build
from tests.helpers import doctored_log, scale_torques, shipped


def _three_link_with_range(tmp_path, low: float, high: float) -> str:
    xml = (models_dir() / "three_link.xml").read_text()
    limited = xml.replace('<joint name="q3"/>',
                          f'<joint name="q3" limited="true" range="{low} {high}"/>')
    assert limited != xml
    path = tmp_path / "three_link_limited.xml"
    path.write_text(limited)
    return str(path)


def test_a_path_that_needs_a_joint_beyond_its_range_is_refused_naming_it_and_the_time(tmp_path):
    arm = {"mjcf": _three_link_with_range(tmp_path, -0.1, 0.65), "tool": "tool"}
    with pytest.raises(UserError, match=r"trajectory: joint 'q3' leaves its range "
                                        r"\[-0.1, 0.65\] at t = \d+\.\d{3} s"):
        build(shipped("arms/three_link_circle.yaml", **{"plant.arm": arm}))


def test_a_range_the_path_stays_inside_lets_it_run(tmp_path):
    arm = {"mjcf": _three_link_with_range(tmp_path, -3.0, 3.0), "tool": "tool"}
    build(shipped("arms/three_link_circle.yaml", duration=0.2, **{"plant.arm": arm}))


def test_a_limit_that_acts_during_the_run_is_logged_with_the_joint_and_its_first_time(tmp_path):
    from afsmc.scenario.build import run

    # the path stays inside [0.38, 1] rad, the start's transient swings q3 below 0.38 rad
    arm = {"mjcf": _three_link_with_range(tmp_path, 0.38, 1.0), "tool": "tool"}
    for engine in ("compiled", "readable"):
        r = run(shipped("arms/three_link_circle.yaml", duration=1.0, **{"plant.arm": arm}),
                engine=engine)
        (event,) = [ev for ev in r.events if ev.message.startswith("joint limit")]
        assert event.level == "warning" and "'q3' at its lower end (0.38 rad)" in event.message
        first = int(np.argmax(r.q[:, 2] < 0.38))  # MuJoCo's rule with margin 0: past the end
        assert event.step == first and r.t[first] == event.t
        assert r.info["joint_limit_steps"] == {"q3": int((r.q[:, 2] < 0.38).sum())}
        assert r.q[:, 2].min() > 0.36  # the constraint held it near its end (0.348 without)


def test_a_run_whose_joints_stay_inside_their_ranges_logs_no_limit(tmp_path):
    from afsmc.scenario.build import run

    arm = {"mjcf": _three_link_with_range(tmp_path, -3.0, 3.0), "tool": "tool"}
    r = run(shipped("arms/three_link_circle.yaml", duration=0.2, **{"plant.arm": arm}))
    assert not [ev for ev in r.events if ev.message.startswith("joint limit")]
    assert "joint_limit_steps" not in r.info


def test_a_log_where_a_limit_acted_validates_leaving_those_states_out_and_tampering_fails(
        tmp_path):

    from afsmc.check.validate import validate_log
    from afsmc.log.logged_run import run_and_log

    arm = {"mjcf": _three_link_with_range(tmp_path, 0.38, 1.0), "tool": "tool"}
    logged = run_and_log(shipped("arms/three_link_circle.yaml", duration=0.6,
                                 **{"plant.arm": arm}), tmp_path / "limit.mcap")
    report = validate_log(logged.path)
    assert report.verdict == "ok", report.table()
    replay = next(c for c in report.checks if c.name == "replay_qd")
    assert "left out: a joint limit acted there" in replay.detail
    path = doctored_log(logged.path, tmp_path / "doctored.mcap", scale_torques)
    assert validate_log(path, trajectory=False).verdict == "FAIL"


def test_a_pose_path_whose_turn_needs_a_wrist_beyond_its_range_is_refused(tmp_path):
    # the tool point's path alone leaves wrist 3 where it starts; the slerp's quarter turn
    # about the vertical needs it turned by about 90 degrees
    xml = (models_dir() / "ur5e.xml").read_text()
    limited = xml.replace('<joint name="wrist_3" axis="0 0 1" armature="0" damping="0"/>',
                          '<joint name="wrist_3" axis="0 0 1" armature="0" damping="0" '
                          'limited="true" range="-0.8 0.8"/>')
    assert limited != xml
    path = tmp_path / "ur5e_limited.xml"
    path.write_text(limited)
    arm = {"mjcf": str(path), "tool": "tool"}
    with pytest.raises(UserError, match=r"trajectory: joint 'wrist_3' leaves its range "
                                        r"\[-0.8, 0.8\] at t = \d+\.\d{3} s"):
        build(shipped("arms/ur5e_pose.yaml", **{"plant.arm": arm}))
    build(shipped("arms/ur5e_pose.yaml", duration=0.9, **{"plant.arm": arm}))  # before it
