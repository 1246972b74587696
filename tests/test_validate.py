"""afsmc validate: passes on fresh logs of every shipped scenario, fails on doctored ones."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from afsmc import log as mcaplog
from afsmc.arm import kinematics as kin
from afsmc.check.checks import Check, ValidationReport
from afsmc.check.tolerances import TOLERANCES
from afsmc.check.validate import validate_data, validate_log
from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import build, run
from afsmc.scenario.shipped import scenarios_dir
from afsmc.scenario.sources import payload_of, true_params
from afsmc.sim.events import payload_per_row

from .helpers import shipped

SCENARIOS = sorted(str(p.relative_to(scenarios_dir())) for p in scenarios_dir().rglob("*.yaml")
                   if "sweeps" not in p.parts)
ALL_CHECKS = {"model", "forward_dynamics", "pinocchio", "tip_sensor", "tau_ext", "replay_q",
              "replay_qd", "trajectory_t", "trajectory_q", "trajectory_tip", "trajectory_tau"}


@pytest.mark.parametrize("relative", SCENARIOS)
def test_validate_passes_on_a_fresh_log_of_every_shipped_scenario(relative, tmp_path):
    scn = shipped(relative)
    short = min(scn.duration, 1.0) if not scn.plant.events else scn.plant.events[-1].t + 0.3
    scn = shipped(relative, duration=min(scn.duration, short))
    logged = run_and_log(scn, tmp_path / "fresh.mcap")
    report = validate_log(logged.path)
    assert report.verdict == "ok", report.table()
    # an arm from an MJCF: its model check is Pinocchio's itself
    expected = ALL_CHECKS - {"pinocchio"} if relative.startswith("arms/") else ALL_CHECKS
    if scn.task != "position":  # and the logged orientation error recomputed
        expected = expected | {"orientation"}
    assert {c.name for c in report.checks if c.ran} == expected


GRASP = {"duration": 0.6,
         "plant.events": [{"t": 0.2, "grasp": {"mass": 2.0, "offset": [0.1, 0.0]}},
                          {"t": 0.4, "release": True}]}


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    path = tmp_path_factory.mktemp("v") / "grasp.mcap"
    run_and_log(shipped("payload_grasp.yaml", **GRASP), path)
    return mcaplog.read(path)


def _failed(report: ValidationReport) -> set[str]:
    return {c.name for c in report.failed}


def test_torques_scaled_by_one_percent_fail_the_replay(fresh, tmp_path):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["tau"] *= 1.01
    path = mcaplog.write(tmp_path / "doctored.mcap", doctored.result,
                         scenario_yaml=fresh.scenario_yaml, model_xml=fresh.model_xml, metrics={})
    report = validate_log(path, trajectory=False)
    assert report.verdict == "FAIL"
    assert report.value("replay_qd") > 1e3 * TOLERANCES["replay_qd"]
    assert main(["validate", str(path), "--no-rerun"]) == 1


def test_a_nudged_state_fails_the_replay(fresh):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["qd"][150, 1] += 1e-6
    report = validate_data(doctored, trajectory=False)
    assert "replay_qd" in _failed(report) and report.value("replay_qd") >= 9e-7


def test_an_edited_model_fails_the_static_check(fresh):
    doctored = copy.deepcopy(fresh)
    xml = doctored.model_xml.replace('mass="5"', 'mass="5.05"')
    assert xml != doctored.model_xml
    doctored.attachments["model.xml"] = xml.encode()
    report = validate_data(doctored, trajectory=False)
    assert {"model", "forward_dynamics"} <= _failed(report) and report.value("model") > 1e-3


def test_a_log_whose_torques_came_from_another_run_fails_the_replay_and_the_rerun(fresh):
    other = run(shipped("payload_grasp.yaml", **GRASP, **{"controller.lambda": [30.0, 60.0]}))
    assert other.steps == fresh.result.steps
    assert np.abs(other.tau - fresh.result.tau).max() > 1.0  # really another run's torques
    doctored = copy.deepcopy(fresh)
    doctored.result.series["tau"] = other.tau.copy()
    report = validate_data(doctored)
    assert {"replay_q", "replay_qd", "trajectory_tau"} <= _failed(report)
    assert "trajectory_q" not in _failed(report)  # the states are this run's: only tau betrays it


def test_the_logged_tau_ext_is_j_transpose_f_ext_at_the_measured_point(fresh):
    report = validate_data(fresh, trajectory=False)
    assert np.abs(fresh.result.F_ext).max() > 1.0  # the check has something to see
    assert report.check("tau_ext").ok


def test_an_altered_f_ext_fails_the_tau_ext_check_although_the_replay_passes(fresh):
    doctored = copy.deepcopy(fresh)
    doctored.result.series["F_ext"] *= 1.01
    report = validate_data(doctored, trajectory=False)
    assert _failed(report) == {"tau_ext"}
    assert report.value("tau_ext") > 1e3 * TOLERANCES["tau_ext"]


def test_tau_ext_from_the_bare_tip_jacobian_during_a_grasp_fails_the_tau_ext_check(fresh):
    """The plant's tool site left at the link-2 tip while the payload moved the contact point."""
    import yaml

    from afsmc.scenario.files import scenario_from_dict

    scn = scenario_from_dict(yaml.safe_load(fresh.scenario_yaml), source="grasp")
    doctored = copy.deepcopy(fresh)
    r = doctored.result
    held = payload_per_row(r.t, payload_of(scn.plant.payload), build(scn).events)
    grasped = [k for k, p in enumerate(held) if p is not None]
    assert len(grasped) > 100
    for k in grasped:
        r.series["tau_ext"][k] = kin.jacobian(r.q[k], true_params(scn), None).T @ r.F_ext[k]
    report = validate_data(doctored, trajectory=False)
    assert "tau_ext" in _failed(report)
    assert report.value("tau_ext") > 1e3 * TOLERANCES["tau_ext"]


def test_validate_command_prints_the_table_with_a_header_on_every_column(tmp_path, capsys):
    logged = run_and_log(shipped("paper/step2_fsmc.yaml", duration=0.3), tmp_path / "a.mcap")
    assert main(["validate", str(logged.path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split() == ["check", "kind", "max", "p99", "tolerance", "result", "what"]
    assert len(lines[2].split()) == 7  # the rule under the header: one dash run per column
    assert any(line.startswith("replay_qd") for line in lines)
    assert lines[-1].startswith("verdict: ok")


def test_validate_refuses_a_missing_file(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "none.mcap")]) == 2
    assert "no such log file" in capsys.readouterr().err


def _check(name, kind, value, tolerance=1.0):
    return Check(name, kind, value, None, tolerance)


def test_the_verdict_is_ok_only_when_a_dynamic_check_ran_and_nothing_failed():
    static = [_check("model", "model", 0.1), _check("tip_sensor", "log", 0.1)]
    dyn_na = Check.not_applicable("replay_q", "dynamic", 1.0, "log.every = 10")
    dyn_skip = Check.skipped("trajectory_q", "dynamic", 1.0, "--no-rerun")
    assert ValidationReport("a", [*static, dyn_na, dyn_skip], []).verdict == "incomplete"
    assert ValidationReport("a", static, []).verdict == "incomplete"
    ran = [*static, dyn_na, _check("trajectory_q", "dynamic", 0.5)]
    assert ValidationReport("a", ran, []).verdict == "ok"
    bad = [*ran, _check("tau_ext", "log", 2.0)]
    assert ValidationReport("a", bad, []).verdict == "FAIL"
    assert ValidationReport("a", [dyn_na, _check("model", "model", np.nan)], []).verdict == "FAIL"


def test_a_check_that_did_not_run_says_why_and_is_neither_ok_nor_failed():
    report = ValidationReport("a", [
        _check("model", "model", 0.1),
        Check.not_applicable("replay_q", "dynamic", 1.0, "log.every = 10"),
        Check.skipped("trajectory_q", "dynamic", 1.0, "--no-rerun")], [])
    assert report.failed == [] and not report.ok
    text = report.table()
    assert "not applicable: log.every = 10" in text and "skipped: --no-rerun" in text
    assert "did not run: replay_q, trajectory_q" in text
    assert "verdict: incomplete (no dynamic check ran" in text


def test_the_analytic_and_mujoco_plants_agree_on_a_closed_loop_run():
    scn = shipped("paper/step3_2_afsmc80.yaml", duration=3.0)
    a, b = run(scn, backend="mujoco"), run(scn, backend="analytic")
    assert np.abs(a.q - b.q).max() < 1e-8
    assert np.abs(a.x - b.x).max() < 1e-8
