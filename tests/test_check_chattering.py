"""afsmc validate on chattering closed loops, where the rerun from t = 0 parts from a right log.

At 1-2 ms the boundary-layer law no longer holds s inside its layer and its gain K / phi drives a
limit cycle that amplifies the last-bit differences between MuJoCo and the analytic plant until
the rerun from t = 0 leaves its tolerances. The rerun restarted at every logged state
(``afsmc.check.resync``) tells such a log from a wrong one: a genuine log validates ok with the
reason printed, and every tampered log still fails, also on these runs and on SMC (36).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from afsmc import log as mcaplog
from afsmc.check.checks import ValidationReport
from afsmc.check.rerun import rerun_residuals
from afsmc.check.tolerances import TOLERANCES
from afsmc.check.validate import validate_data
from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import run

from .helpers import shipped

#: chattering runs: (scenario, overrides); the first three part from their rerun from t = 0
RUNS = {
    "boundary_rod_1ms": ("baselines/smc_boundary.yaml",
                         {"dt": 0.001, "plant.links": "rod", "duration": 1.4}),
    "boundary_point_2ms": ("baselines/smc_boundary.yaml",
                           {"dt": 0.002, "plant.links": "point", "duration": 1.0}),
    "boundary_rod_1ms_every10": ("baselines/smc_boundary.yaml",
                                 {"dt": 0.001, "plant.links": "rod", "duration": 1.4,
                                  "log.every": 10}),
    "smc36_rod_2ms": ("paper/step1_smc.yaml", {"dt": 0.002, "plant.links": "rod",
                                               "duration": 1.0}),
}
PARTING = ["boundary_rod_1ms", "boundary_point_2ms", "boundary_rod_1ms_every10"]
FULL_RATE = ["boundary_rod_1ms", "smc36_rod_2ms"]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    root, cache = tmp_path_factory.mktemp("chatter"), {}

    def get(name: str):
        if name not in cache:
            relative, overrides = RUNS[name]
            scn = shipped(relative, **overrides)
            logged = run_and_log(scn, root / f"{name}.mcap")
            assert logged.result.status == "ok"
            assert logged.metrics["chattering_1"] > 100.0  # N m per step: it chatters
            cache[name] = (scn, logged.path, mcaplog.read(logged.path))
        return cache[name]

    return get


def _failed(report: ValidationReport) -> set[str]:
    return {c.name for c in report.failed}


@pytest.mark.parametrize("name", PARTING)
def test_a_chattering_log_whose_rerun_from_t0_parts_validates_ok_with_the_reason(logs, name):
    scn, _, data = logs(name)
    every = scn.log.every
    _, free = rerun_residuals(data.result, run(scn, backend="analytic"), every=every)
    assert free["tau"].max() > TOLERANCES["trajectory_tau"]  # the rerun from t = 0 does part
    report = validate_data(data, name=name)
    assert report.verdict == "ok", report.table()
    note = report.notes[-1]
    assert "parts from the log at t = " in note and "amplifies the last-bit" in note
    assert "restarted at every logged state agrees" in note
    assert "restarted at every logged state" in report.check("trajectory_tau").detail


def test_validate_prints_where_and_why_the_comparison_from_t0_stopped(logs, capsys):
    _, path, _ = logs("boundary_point_2ms")
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "the rerun from t = 0 parts from the log at t = " in out
    assert out.strip().splitlines()[-1].startswith("verdict: ok")


@pytest.mark.parametrize("name", FULL_RATE)
def test_torques_scaled_by_one_percent_fail_on_a_chattering_log(logs, name):
    _, _, data = logs(name)
    doctored = copy.deepcopy(data)
    doctored.result.series["tau"] *= 1.01
    report = validate_data(doctored, name=name)
    assert {"replay_qd", "trajectory_tau"} <= _failed(report), report.table()
    assert report.value("replay_qd") > 1e3 * TOLERANCES["replay_qd"]


@pytest.mark.parametrize("name", FULL_RATE)
def test_another_runs_torques_fail_on_a_chattering_log(logs, name):
    scn, _, data = logs(name)
    other = run(scn.model_copy(update={"controller": scn.controller.model_copy(
        update={"lam": [30.0, 60.0]})}))
    assert other.steps == data.result.steps and np.abs(other.tau - data.result.tau).max() > 1.0
    doctored = copy.deepcopy(data)
    doctored.result.series["tau"] = other.tau.copy()
    report = validate_data(doctored, name=name)
    assert {"replay_q", "replay_qd", "trajectory_tau"} <= _failed(report), report.table()


@pytest.mark.parametrize("name", FULL_RATE)
def test_a_nudged_state_fails_on_a_chattering_log(logs, name):
    _, _, data = logs(name)
    doctored = copy.deepcopy(data)
    doctored.result.series["qd"][150, 1] += 1e-6
    report = validate_data(doctored, name=name, trajectory=False)
    assert "replay_qd" in _failed(report) and report.value("replay_qd") >= 9e-7


@pytest.mark.parametrize("name", FULL_RATE)
def test_an_edited_model_fails_on_a_chattering_log(logs, name):
    _, _, data = logs(name)
    doctored = copy.deepcopy(data)
    xml = doctored.model_xml.replace('mass="5"', 'mass="5.05"')
    assert xml != doctored.model_xml
    doctored.attachments["model.xml"] = xml.encode()
    report = validate_data(doctored, name=name, trajectory=False)
    assert {"model", "forward_dynamics"} <= _failed(report) and report.value("model") > 1e-3


def test_torques_scaled_by_one_percent_fail_on_a_thinned_chattering_log(logs):
    _, _, data = logs("boundary_rod_1ms_every10")
    doctored = copy.deepcopy(data)
    doctored.result.series["tau"] *= 1.01
    report = validate_data(doctored, name="thinned")
    assert "trajectory_tau" in _failed(report), report.table()


def test_a_state_nudged_after_the_parting_fails_a_thinned_chattering_log(logs):
    """No per-step replay covers a thinned log: the rows after the rerun from t = 0 parted are
    judged by the rerun restarted at every logged state, which sees the nudge."""
    _, _, data = logs("boundary_rod_1ms_every10")
    doctored = copy.deepcopy(data)
    row = int(np.searchsorted(data.result.t, 1.3))
    doctored.result.series["q"][row, 0] += 1e-6
    report = validate_data(doctored, name="thinned nudged")
    assert report.verdict == "FAIL" and "trajectory_q" in _failed(report), report.table()
    assert "disagrees with it too (first at t = 1.3 s" in report.notes[-1]
