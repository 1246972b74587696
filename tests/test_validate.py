"""afsmc validate: passes on fresh logs of every shipped scenario, fails on doctored ones."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from afsmc import log as mcaplog
from afsmc.check.validate import validate_data, validate_log
from afsmc.cli import main
from afsmc.scenario.shipped import scenarios_dir
from afsmc.study.logged_run import run_and_log

from .helpers import shipped

SCENARIOS = sorted(str(p.relative_to(scenarios_dir())) for p in scenarios_dir().rglob("*.yaml")
                   if "sweeps" not in p.parts)


@pytest.mark.parametrize("relative", SCENARIOS)
def test_validate_passes_on_a_fresh_log_of_every_shipped_scenario(relative, tmp_path):
    scn = shipped(relative)
    short = min(scn.duration, 1.0) if not scn.plant.events else scn.plant.events[-1].t + 0.3
    scn = shipped(relative, duration=min(scn.duration, short))
    logged = run_and_log(scn, tmp_path / "fresh.mcap")
    report = validate_log(logged.path)
    assert report.ok, report.table()
    assert {c.name for c in report.checks} == {"model", "tip_sensor", "replay_q", "replay_qd",
                                               "trajectory_q", "trajectory_tip"}


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    scn = shipped("payload_grasp.yaml", duration=0.6,
                  **{"plant.events": [{"t": 0.2, "grasp": {"mass": 2.0, "offset": [0.1, 0.0]}},
                                      {"t": 0.4, "release": True}]})
    path = tmp_path_factory.mktemp("v") / "grasp.mcap"
    run_and_log(scn, path)
    return mcaplog.read(path)


def test_torques_scaled_by_one_percent_fail_the_replay(fresh, tmp_path):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["tau"] *= 1.01
    path = mcaplog.write(tmp_path / "doctored.mcap", doctored.result,
                         scenario_yaml=fresh.scenario_yaml, model_xml=fresh.model_xml, metrics={})
    report = validate_log(path, trajectory=False)
    assert not report.ok
    assert report.value("replay_qd") > 1e3 * report.checks[0].tolerance
    assert main(["validate", str(path), "--no-rerun"]) == 1


def test_a_nudged_state_fails_the_replay(fresh):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["qd"][150, 1] += 1e-6
    report = validate_data(doctored, trajectory=False)
    assert not report.ok and report.value("replay_qd") >= 9e-7


def test_an_edited_model_fails_the_static_check(fresh):
    doctored = copy.deepcopy(fresh)
    xml = doctored.model_xml.replace('mass="5"', 'mass="5.05"')
    assert xml != doctored.model_xml
    doctored.attachments["model.xml"] = xml.encode()
    report = validate_data(doctored, trajectory=False)
    assert not report.ok and report.value("model") > 1e-3


def test_a_log_whose_torques_came_from_another_run_fails_the_trajectory_check(fresh):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["q"][200:] += 1e-5  # a different run from t = 0.1 s
    report = validate_data(doctored)
    failed = {c.name for c in report.checks if not c.ok}
    assert "trajectory_q" in failed


def test_validate_command_prints_the_table_and_exits_0(tmp_path, capsys):
    logged = run_and_log(shipped("paper/step2_fsmc.yaml", duration=0.3), tmp_path / "a.mcap")
    assert main(["validate", str(logged.path)]) == 0
    out = capsys.readouterr().out
    assert "replay_qd" in out and "verdict: ok" in out


def test_validate_refuses_a_missing_file(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "none.mcap")]) == 2
    assert "no such log file" in capsys.readouterr().err


def test_the_analytic_and_mujoco_plants_agree_on_a_closed_loop_run():
    from afsmc.scenario.build import run

    scn = shipped("paper/step3_2_afsmc80.yaml", duration=3.0)
    a, b = run(scn, backend="mujoco"), run(scn, backend="analytic")
    assert np.abs(a.q - b.q).max() < 1e-8
    assert np.abs(a.x - b.x).max() < 1e-8
