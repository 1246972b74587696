"""Arm scenarios (``plant.arm``): shipped, listed, run, logged and validated against Pinocchio;
what cannot run is refused with one line and exit code 2."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from afsmc import log as mcaplog
from afsmc.check.validate import validate_data
from afsmc.cli import main
from afsmc.scenario.build import run
from afsmc.scenario.files import scenario_from_dict
from afsmc.scenario.shipped import scenario_path

ARM_SCENARIOS = ["arms/puma_circle.yaml", "arms/ur5e_grasp.yaml", "arms/three_link_circle.yaml"]


def _raw(relative: str, **changes) -> dict:
    raw = yaml.safe_load(scenario_path(relative).read_text())
    for key, value in changes.items():
        node = raw
        *parents, leaf = key.split(".")
        for p in parents:
            node = node[p]
        node[leaf] = value
    return raw


def _write(tmp_path, raw: dict, name: str = "arm.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(raw))
    return path


def test_afsmc_scenarios_lists_the_shipped_arm_scenarios(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for relative in ARM_SCENARIOS:
        assert relative in out


@pytest.mark.parametrize("relative", ARM_SCENARIOS)
def test_each_shipped_arm_scenario_is_valid_and_names_a_shipped_arm(relative):
    scn = scenario_from_dict(yaml.safe_load(scenario_path(relative).read_text()))
    assert scn.plant.arm in ("puma560", "ur5e", "three_link")


def test_naming_the_paper_arm_changes_nothing_of_its_run():
    raw = _raw("paper/step3_2_afsmc80.yaml", duration=0.2)
    named = dict(raw, plant={**(raw.get("plant") or {}), "arm": "two_link_elbow"})
    a, b = run(scenario_from_dict(raw)), run(scenario_from_dict(named))
    for key in ("q", "qd", "tau", "x"):
        np.testing.assert_array_equal(a.series[key], b.series[key])


def _short_log(tmp_path, relative: str, duration: float, **changes):
    raw = _raw(relative, duration=duration, **changes)
    path, out = _write(tmp_path, raw), tmp_path / "arm.mcap"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    return mcaplog.read(out)


def test_a_puma_run_logs_its_six_joints_and_three_axes_and_validates_against_pinocchio(tmp_path):
    data = _short_log(tmp_path, "arms/puma_circle.yaml", 0.25)
    r = data.result
    assert r.q.shape[1] == 6 and r.x.shape[1] == 3 and r.terms["nullspace"].shape[1] == 6
    assert r.info["joints"] == ("q1", "q2", "q3", "q4", "q5", "q6")
    report = validate_data(data, name="puma")
    assert report.verdict == "ok", report.table()
    assert report.value("model") < 1e-12 and report.value("replay_qd") < 1e-12
    tf = {name for name in data.topics}
    assert {"/tf", "/scene", "/joint_states"} <= tf


def test_an_arm_log_is_drawn_from_its_own_model_and_gets_a_layout(tmp_path):
    from afsmc.view.animate import animate_log

    _short_log(tmp_path, "arms/three_link_circle.yaml", 0.2)
    gif = animate_log(tmp_path / "arm.mcap", tmp_path / "arm.gif", fps=10)
    assert gif.frames == 3 and gif.path.stat().st_size > 0
    assert main(["layout", str(tmp_path / "arm.mcap"), "--out", str(tmp_path / "l.json")]) == 0
    from afsmc.view.layouts import layout_for_log, message_paths

    paths = message_paths(layout_for_log(tmp_path / "arm.mcap"))
    # three joints, two task axes, the posture term as a joint torque
    assert "/control.tau[2]" in paths and "/control.nullspace[2]" in paths
    assert "/task.e[1]" in paths and "/task.e[2]" not in paths
    assert "/joint_states.joints[2].position" in paths


def test_a_grasp_on_the_ur5e_is_validated_with_the_payload_held_at_each_row(tmp_path):
    events = [{"t": 0.1, "grasp": {"mass": 1.5, "offset": [0.0, 0.0, 0.05]}},
              {"t": 0.2, "release": True}]
    data = _short_log(tmp_path, "arms/ur5e_grasp.yaml", 0.3, **{"plant.events": events})
    assert [e.kind for e in data.result.events][:2] == ["grasp", "release"]
    report = validate_data(data, name="ur5e", trajectory=False)
    assert report.verdict == "ok", report.table()


def test_a_one_percent_mass_edit_in_the_attached_model_fails_validation_by_its_motion(tmp_path):
    """Both engines read the edited file, so they agree on its M: the logged motion does not."""
    data = _short_log(tmp_path, "arms/three_link_circle.yaml", 0.1)
    xml = data.model_xml
    assert xml is not None and 'mass="3"' in xml
    edited = dataclasses.replace(data, attachments={
        **data.attachments, "model.xml": xml.replace('mass="3"', 'mass="3.03"').encode()})
    report = validate_data(edited, name="edited", trajectory=False)
    assert report.verdict == "FAIL"
    assert report.check("model").ok and report.value("model") < 1e-12
    assert not report.check("replay_qd").ok and report.value("replay_qd") > 1e-7


def _refused(tmp_path, capsys, raw: dict, needle: str) -> None:
    path, out = _write(tmp_path, raw), tmp_path / "never.mcap"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err, err
    assert not out.exists()


SERVO_ARM = """<mujoco><worldbody><body name="a"><joint name="shoulder" axis="0 -1 0"/>
  <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.03" mass="2"/><body name="b" pos="0.5 0 0">
  <joint name="elbow" axis="0 -1 0"/><geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03"
  mass="1"/>
  <site name="tip" pos="0.4 0 0"/></body></body></worldbody>
  <actuator><motor joint="shoulder"/><position name="elbow_servo" joint="elbow" kp="50"/>
  </actuator></mujoco>"""


def test_an_mjcf_with_a_position_servo_is_refused_with_one_line(tmp_path, capsys):
    (tmp_path / "servo.xml").write_text(SERVO_ARM)
    raw = _raw("arms/three_link_circle.yaml")
    raw["plant"] = {"arm": {"mjcf": str(tmp_path / "servo.xml"), "tool": "tip"}}
    raw["initial"] = {"q": [0.5, 0.5]}
    _refused(tmp_path, capsys, raw, "actuator 'elbow_servo' on joint 'elbow' is not a torque")


def test_an_mjcf_with_a_floating_base_is_refused_with_one_line(tmp_path, capsys):
    floating = SERVO_ARM.replace('<body name="a">', '<body name="base"><freejoint name="root"/>'
                                 '<geom size="0.1" mass="5"/><body name="a">').replace(
        "</body></body></worldbody>", "</body></body></body></worldbody>")
    (tmp_path / "floating.xml").write_text(floating)
    raw = _raw("arms/three_link_circle.yaml")
    raw["plant"] = {"arm": {"mjcf": str(tmp_path / "floating.xml"), "tool": "tip"}}
    raw["initial"] = {"q": [0.5, 0.5]}
    _refused(tmp_path, capsys, raw, "joint 'root' of body 'base' is a free joint")


def test_an_unreachable_path_is_refused_with_one_line(tmp_path, capsys):
    raw = _raw("arms/puma_circle.yaml", **{"trajectory.centre": [2.0, 0.0, 0.5]})
    _refused(tmp_path, capsys, raw, "initial.tip_offset: the tool cannot reach")
    raw["initial"].pop("tip_offset")
    _refused(tmp_path, capsys, raw, "trajectory: the arm cannot reach the path at t = 0.000 s")


def test_a_path_through_a_singular_pose_is_refused_with_one_line(tmp_path, capsys):
    # the planar three-link arm stretched out: its reach is 1.4 m, the circle touches 1.3999 m
    raw = _raw("arms/three_link_circle.yaml", **{"trajectory.centre": [0.0, 1.2499],
                                                 "trajectory.radius": 0.15})
    raw["initial"] = {"q": [1.4, 0.2, 0.2]}
    _refused(tmp_path, capsys, raw, "of a singular pose at t =")


def test_a_vector_of_the_wrong_dimension_names_the_field(tmp_path, capsys):
    raw = _raw("arms/puma_circle.yaml", **{"trajectory.centre": [0.5, 0.2]})
    _refused(tmp_path, capsys, raw, "trajectory.centre: give 3 numbers")


def test_a_law_that_names_no_law_is_refused_with_one_line_on_an_mjcf_arm(tmp_path, capsys):
    raw = _raw("arms/puma_circle.yaml", controller={"type": "pid"})
    _refused(tmp_path, capsys, raw, "controller: unknown type 'pid'")


def _robosuite_panda():
    import importlib.util
    from pathlib import Path

    spec = importlib.util.find_spec("robosuite")
    if spec is None or spec.origin is None:
        pytest.skip("robosuite is not installed (pip install robosuite): it ships the Panda")
    path = Path(spec.origin).parent / "models/assets/robots/panda/robot.xml"
    if not path.is_file():
        pytest.skip(f"robosuite ships no {path}")
    return path


def test_robosuites_panda_runs_and_validates_against_pinocchio(tmp_path):
    """A real robot model from a package: meshes, joint damping, ctrl ranges, Euler."""
    path = _robosuite_panda()
    raw = _raw("arms/puma_circle.yaml", duration=0.3)
    raw["plant"] = {"arm": {"mjcf": str(path), "tool": "right_hand"}}
    raw["trajectory"] = {"type": "circle", "centre": [0.4, 0.0, 0.2], "normal": [0, 0, 1],
                         "radius": 0.05, "period": 4}
    raw["initial"] = {"q": [0.0, 0.196, 0.0, -2.618, 0.0, 2.94, 0.785],
                      "tip_offset": [0.0, 0.0, 0.0]}
    out = tmp_path / "panda.mcap"
    assert main(["run", str(_write(tmp_path, raw)), "--out", str(out), "--quiet"]) == 0
    report = validate_data(mcaplog.read(out), name="panda", trajectory=False)
    assert report.verdict == "ok", report.table()


def test_a_sweep_over_an_arm_scenario_gives_one_row_per_run(tmp_path):
    import csv

    sweep = tmp_path / "arm_sweep.yaml"
    sweep.write_text(yaml.safe_dump({
        "name": "arm_sweep", "base": str(scenario_path("arms/three_link_circle.yaml")),
        "set": {"duration": 0.1}, "grid": {"nominal.mass_scale": [0.8, 1.2]}}))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert {r["nominal.mass_scale"] for r in rows} == {"0.8", "1.2"}


def test_afsmc_laws_arm_lists_a_laws_parameters_on_any_arm(capsys):
    assert main(["laws", "--arm", "afsmc80"]) == 0
    out = capsys.readouterr().out
    assert "nullspace" in out and "regularisation" in out
    assert "afsmc.control.adaptive_fuzzy.AFSMC80" in out
    assert main(["laws", "--arm", "pid"]) == 2


def test_sensor_noise_reaches_the_controller_only_and_the_log_still_validates(tmp_path):
    noise = {"tip_position": 1e-4, "joint_velocity": 1e-3}
    quiet = _short_log(tmp_path, "arms/three_link_circle.yaml", 0.1)
    noisy = _short_log(tmp_path, "arms/three_link_circle.yaml", 0.1, noise=noise)
    assert not np.array_equal(quiet.result.tau, noisy.result.tau)
    # the log holds the true tool point of the true joint angles: the kinematics still agree
    report = validate_data(noisy, name="noisy")
    assert report.verdict == "ok", report.table()


def test_an_arm_run_can_be_served_live_and_writes_the_same_log(tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    raw = _raw("arms/three_link_circle.yaml", duration=0.05)
    out = tmp_path / "live.mcap"
    assert main(["run", str(_write(tmp_path, raw)), "--out", str(out), "--quiet", "--live",
                 "--port", str(port), "--speed", "10"]) == 0
    data = mcaplog.read(out)
    assert data.result.steps == 101 and data.result.q.shape[1] == 3


def test_the_issues_example_runs_as_written_starting_on_its_path(tmp_path):
    raw = {"name": "puma_circle", "duration": 0.2,
           "plant": {"arm": "puma560", "payload": {"mass": 1.0, "offset": [0.0, 0.0, 0.05]}},
           "nominal": {"mass_scale": 0.85, "length_scale": 1.05},
           "controller": {"type": "afsmc80", "lambda": 30, "nullspace": {"kp": 20, "kd": 5}},
           "trajectory": {"type": "circle", "centre": [0.5, 0.2, 0.4], "normal": [0, 0, 1],
                          "radius": 0.1, "period": 4}}
    out = tmp_path / "issue.mcap"
    assert main(["run", str(_write(tmp_path, raw)), "--out", str(out), "--quiet"]) == 0
    r = mcaplog.read(out).result
    assert np.linalg.norm(r.e[0]) < 1e-9 and np.linalg.norm(r.e, axis=1).max() < 2e-3


def test_the_run_summary_shows_every_task_axis_and_every_joint(tmp_path, capsys):
    assert main(["run", "arms/puma_circle", "--set", "duration=0.1",
                 "--out", str(tmp_path / "p.mcap")]) == 0
    lines = capsys.readouterr().out.splitlines()
    axes = next(line for line in lines if line.startswith("task axis"))
    joints = next(line for line in lines if line.startswith("joint "))
    assert axes.split()[2:] == ["x", "y", "z"]
    assert joints.split()[1:] == ["1", "2", "3", "4", "5", "6"]
