"""Thinned logs (log.every > 1): checked at the logged times, and never "ok" without a
dynamic check; a plant whose physics differ from eq. (1) fails with and without the rerun."""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import pytest

from afsmc import log as mcaplog
from afsmc.check.validate import validate_data, validate_log
from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import run
from afsmc.scenario.files import to_yaml
from afsmc.scenario.shipped import scenario_path

from .helpers import shipped

SCENARIO = "paper/step3_2_afsmc80.yaml"
DAMPING = 0.05  # N m s/rad on both joints: a force eq. (1) does not have


def _with_damping(xml: str) -> str:
    spec = mujoco.MjSpec.from_string(xml)
    for joint in spec.joints:
        joint.damping = [DAMPING, 0.0, 0.0]
    spec.compile()
    return spec.to_xml()


@pytest.fixture(scope="module")
def thinned(tmp_path_factory):
    """`afsmc run scenarios/paper/step3_2_afsmc80.yaml --set duration=1 --set log.every=10`."""
    path = tmp_path_factory.mktemp("thin") / "thin.mcap"
    assert main(["run", str(scenario_path(SCENARIO)), "--set", "duration=1",
                 "--set", "log.every=10", "--out", str(path), "--quiet"]) == 0
    return path


@pytest.fixture(scope="module")
def damped(tmp_path_factory):
    """Logs of a run on a MuJoCo plant with joint damping (its true model attached), full rate
    and thinned: what a plant whose physics differ from eq. (1) writes."""
    import afsmc.sim.plant as plant_module

    real = plant_module.build_spec

    def damped_spec(*args, **kwargs):
        spec = real(*args, **kwargs)
        for joint in spec.joints:
            joint.damping = [DAMPING, 0.0, 0.0]
        return spec

    folder = tmp_path_factory.mktemp("damped")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plant_module, "build_spec", damped_spec)
        run_and_log(shipped(SCENARIO, duration=1.0), folder / "full.mcap")
        run_and_log(shipped(SCENARIO, duration=1.0, **{"log.every": 10}), folder / "thin.mcap")
    return {"full": mcaplog.read(folder / "full.mcap"), "thin": mcaplog.read(folder / "thin.mcap")}


def _failed(report) -> set[str]:
    return {c.name for c in report.failed}


def test_a_thinned_log_of_a_correct_run_validates_ok_at_the_logged_times(thinned, capsys):
    assert main(["validate", str(thinned)]) == 0
    assert "verdict: ok" in capsys.readouterr().out
    report = validate_log(thinned)
    assert {c.name for c in report.checks if c.result == "n/a"} == {"replay_q", "replay_qd"}
    assert "torques between logged rows are unknown" in report.check("replay_q").what
    assert report.value("trajectory_q") <= 1e-10 and report.value("trajectory_t") == 0.0


def test_a_thinned_log_without_the_rerun_is_incomplete_not_ok(thinned, capsys):
    assert main(["validate", str(thinned), "--no-rerun"]) == 1
    out = capsys.readouterr().out
    assert "verdict: incomplete (no dynamic check ran" in out and "verdict: ok" not in out
    assert "skipped: --no-rerun" in out


def test_damping_edited_into_the_model_of_a_thinned_log_fails_with_and_without_the_rerun(
        tmp_path, capsys):
    scn = shipped(SCENARIO, duration=1.0)
    result = run(scn)
    path = mcaplog.write(tmp_path / "edited.mcap", result, scenario_yaml=to_yaml(scn),
                         model_xml=_with_damping(result.info["model_xml"]), metrics={}, every=10)
    assert main(["validate", str(path)]) == 1
    assert main(["validate", str(path), "--no-rerun"]) == 1
    out = capsys.readouterr().out
    assert out.count("verdict: FAIL (failed: forward_dynamics)") == 2


def test_a_damped_plant_fails_a_thinned_log_with_and_without_the_rerun(damped):
    with_rerun = validate_data(damped["thin"])
    assert {"forward_dynamics", "trajectory_q", "trajectory_tip", "trajectory_tau"} <= \
        _failed(with_rerun)
    without = validate_data(damped["thin"], trajectory=False)
    assert without.verdict == "FAIL" and _failed(without) == {"forward_dynamics"}


def test_a_damped_plant_behind_an_undamped_model_fails_every_dynamic_check_that_runs(damped):
    """The attached model lies (no damping): only the logged motion can betray the plant."""
    undamped = mujoco.MjSpec.from_string(damped["full"].model_xml)
    for joint in undamped.joints:
        joint.damping = [0.0, 0.0, 0.0]
    undamped.compile()
    lies = {}
    for key, data in damped.items():
        lies[key] = copy.deepcopy(data)
        lies[key].attachments["model.xml"] = undamped.to_xml().encode()
    full = validate_data(lies["full"], trajectory=False)
    assert _failed(full) == {"replay_q", "replay_qd"}
    assert full.value("replay_qd") > 1e3 * full.check("replay_qd").tolerance
    assert "trajectory_q" in _failed(validate_data(lies["thin"]))
    assert validate_data(lies["thin"], trajectory=False).verdict == "incomplete"


def test_a_thinned_log_with_torques_from_another_run_fails_the_rerun(thinned):
    doctored = mcaplog.read(thinned)
    other = run(shipped(SCENARIO, duration=1.0, **{"controller.lambda": [30.0, 60.0]}))
    doctored.result.series["tau"] = other.tau[::10].copy()
    assert np.abs(doctored.result.tau - mcaplog.read(thinned).result.tau).max() > 1.0
    report = validate_data(doctored)
    assert _failed(report) == {"trajectory_tau"}  # the states are this run's: only tau differs


def test_a_thinned_log_with_a_row_missing_fails_the_time_check(tmp_path):
    scn = shipped(SCENARIO, duration=0.5)
    full = run(scn)
    keep = np.delete(np.arange(full.steps), 333)  # one control step lost before thinning
    full.t = full.t[keep]
    full.series = {k: v[keep] for k, v in full.series.items()}
    full.terms = {k: v[keep] for k, v in full.terms.items()}
    full.state = full.state[keep]
    path = mcaplog.write(tmp_path / "gap.mcap", full, scenario_yaml=to_yaml(scn),
                         model_xml=full.info["model_xml"], metrics={}, every=10)
    report = validate_log(path)
    assert {"trajectory_t", "trajectory_q"} <= _failed(report)
