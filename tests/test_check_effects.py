"""afsmc validate on logs of plants with effects beyond eq. (1) (the battery's effects).

Where the analytic model includes an effect exactly (damping, armature, rods, control delay,
quantization, torque limits) every check runs and passes on a fresh log, and a log whose
attached model or scenario disagrees with what was run fails. Friction loss has no closed form:
the dynamic checks say why they do not apply, the static ones still run, and the verdict is
"incomplete", never ok and never FAIL.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from afsmc import log as mcaplog
from afsmc.check.checks import ValidationReport
from afsmc.check.rounding import boundary_distance, first_rounding_tie
from afsmc.check.validate import validate_data
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.files import scenario_from_dict
from afsmc.study.shared import paper_raw

ALL_CHECKS = {"model", "forward_dynamics", "pinocchio", "tip_sensor", "tau_ext", "replay_q",
              "replay_qd", "trajectory_t", "trajectory_q", "trajectory_tip", "trajectory_tau"}
STATIC = {"model", "forward_dynamics", "pinocchio", "tip_sensor", "tau_ext"}
DYNAMIC = ALL_CHECKS - STATIC

#: One level of each effect, as the battery sets it (afsmc.study.battery.EFFECTS).
EXACT = {
    "joint_damping": {"plant.joint_damping": [1.0, 1.0]},
    "armature": {"plant.armature": [0.03, 0.03]},
    "links": {"plant.links": "rod"},
    "control_delay": {"plant.control_delay": 2},
    "quantization": {"noise.quantization.joint_position": 1e-4,
                     "noise.quantization.tip_position": 1e-4},
    "torque_limit": {"plant.torque_limit": [200.0, 200.0]},
}
FRICTION = {"plant.joint_friction": [1.0, 1.0]}
DURATION = 0.5  # s: 1000 control steps of the paper's 0.5 ms


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A fresh MuJoCo log of the SMC paper scenario per effect, read back, made on first use."""
    root, cache = tmp_path_factory.mktemp("effects"), {}

    def get(name: str) -> mcaplog.LogData:
        if name not in cache:
            keys = FRICTION if name == "joint_friction" else EXACT[name]
            scn = scenario_from_dict(paper_raw("smc36", duration=DURATION, **keys), source=name)
            logged = run_and_log(scn, root / f"{name}.mcap")
            assert logged.result.status == "ok"
            cache[name] = mcaplog.read(logged.path)
        return cache[name]

    return get


def _ran(report: ValidationReport) -> set[str]:
    return {c.name for c in report.checks if c.ran}


def _failed(report: ValidationReport) -> set[str]:
    return {c.name for c in report.failed}


def _with_model(data: mcaplog.LogData, old: str, new: str) -> mcaplog.LogData:
    doctored = copy.deepcopy(data)
    xml = doctored.model_xml.replace(old, new)
    assert xml != doctored.model_xml, f"{old!r} is not in the model"
    doctored.attachments["model.xml"] = xml.encode()
    return doctored


def _with_scenario(data: mcaplog.LogData, section: str, key: str, value) -> mcaplog.LogData:
    doctored = copy.deepcopy(data)
    raw = yaml.safe_load(doctored.scenario_yaml)
    raw[section][key] = value
    doctored.attachments["scenario.yaml"] = yaml.safe_dump(raw).encode()
    return doctored


@pytest.mark.parametrize("effect", sorted(EXACT))
def test_every_check_runs_and_passes_on_a_fresh_log_of_an_effect_the_model_includes(
        logs, effect):
    report = validate_data(logs(effect), name=effect)
    assert report.verdict == "ok", report.table()
    assert _ran(report) == ALL_CHECKS


def test_the_effects_are_really_in_the_logged_runs(logs):
    """Each effect changes the motion or the torques, so the passing checks above saw it."""
    base = logs("quantization").result  # any effect's run differs from the others
    for effect in ("joint_damping", "armature", "links", "control_delay", "torque_limit"):
        other = logs(effect).result
        assert np.abs(other.tau - base.tau).max() > 1e-3, effect
    assert np.abs(logs("torque_limit").result.tau).max() == pytest.approx(200.0)


def test_friction_loss_makes_the_dynamic_checks_not_applicable_and_the_verdict_incomplete(logs):
    report = validate_data(logs("joint_friction"), name="friction")
    assert report.verdict == "incomplete", report.table()
    # Pinocchio has no friction-loss constraint either: its check says so and does not run
    assert _ran(report) == STATIC - {"pinocchio"} and not report.failed
    assert "frictionloss" in report.check("pinocchio").why
    for name in DYNAMIC:
        check = report.check(name)
        assert check.result == "n/a" and "friction loss is a constraint force" in check.why
    assert "friction loss" in report.verdict_line()


def test_the_friction_force_mujoco_applies_is_real_and_within_the_declared_friction_loss(logs):
    """The forward-dynamics check of a friction log is not vacuous: without the friction force
    that MuJoCo reports, eq. (1) would not explain MuJoCo's motion."""
    report = validate_data(_with_scenario(logs("joint_friction"), "plant", "joint_friction",
                                          [0.0, 0.0]), name="friction undeclared")
    assert "forward_dynamics" in _failed(report)
    assert report.value("forward_dynamics") > 1e3 * report.check("forward_dynamics").tolerance


DOCTORED_MODELS = {
    # effect: (text in the attached model.xml, what it is edited to, the check that must fail)
    "joint_damping": ('name="q1" damping="1"', 'name="q1" damping="2"', "forward_dynamics"),
    "armature": ('name="q2" armature="0.03"', 'name="q2" armature="0.06"', "model"),
    "links": ('pos="0.5 0 0" mass="5"', 'pos="0.55 0 0" mass="5"', "model"),
}


@pytest.mark.parametrize("effect", sorted(DOCTORED_MODELS))
def test_a_model_with_another_level_of_the_effect_than_the_scenario_declares_fails(logs, effect):
    old, new, check = DOCTORED_MODELS[effect]
    report = validate_data(_with_model(logs(effect), old, new), name=effect, trajectory=False)
    assert report.verdict == "FAIL" and check in _failed(report), report.table()


DOCTORED_SCENARIOS = {
    # effect: (section, key, value the attached scenario is edited to)
    "links": ("plant", "links", "point"),
    "control_delay": ("plant", "control_delay", 1),
    "quantization": ("noise", "quantization", {"joint_position": 2e-4, "tip_position": 1e-4}),
    "torque_limit": ("plant", "torque_limit", [150.0, 150.0]),
}


@pytest.mark.parametrize("effect", sorted(DOCTORED_SCENARIOS))
def test_a_scenario_that_declares_another_level_than_was_run_fails(logs, effect):
    section, key, value = DOCTORED_SCENARIOS[effect]
    report = validate_data(_with_scenario(logs(effect), section, key, value), name=effect)
    assert report.verdict == "FAIL", report.table()
    assert _failed(report) & {"model", "trajectory_q", "trajectory_tau"}


@pytest.mark.parametrize("effect", ["control_delay", "joint_friction"])
def test_damping_edited_into_a_model_whose_scenario_has_none_fails(logs, effect):
    doctored = _with_model(logs(effect), '<joint name="q1"', '<joint name="q1" damping="0.5"')
    report = validate_data(doctored, name=effect, trajectory=False)
    assert "forward_dynamics" in _failed(report), report.table()


def test_more_friction_in_the_model_than_the_scenario_declares_fails(logs):
    doctored = _with_model(logs("joint_friction"), 'name="q2" frictionloss="1"',
                           'name="q2" frictionloss="3"')
    report = validate_data(doctored, name="friction", trajectory=False)
    assert "forward_dynamics" in _failed(report), report.table()


def test_a_measurement_lies_on_a_rounding_boundary_halfway_between_two_steps():
    d = boundary_distance(np.array([0.15, 0.1, 0.2499999, -0.05]), 0.1)
    assert d == pytest.approx([0.0, 0.05, 1e-7, 0.0], abs=1e-12)


def test_the_first_rounding_tie_is_the_first_step_within_the_margin_of_a_quantized_value():
    q = np.full((10, 2), 0.012)  # 0.012 rad is 0.002 from the 0.01 boundary of a 0.02 step
    q[6, 1] = 0.01 + 3e-12
    q[8, 0] = 0.01
    x = np.full((10, 2), 0.03 + 1e-13)  # on a boundary, but the tip is not quantized
    steps = {"joint_position": 0.02, "tip_position": 0.0}
    agreement = {"joint_position": 1e-12, "tip_position": 1e-12}
    tie = first_rounding_tie({"joint_position": q, "tip_position": x}, steps, agreement,
                             before=10)
    assert tie is not None and (tie.step, tie.quantity) == (6, "joint_position")
    assert tie.distance == pytest.approx(3e-12) and tie.margin == pytest.approx(1e-11)
    assert first_rounding_tie({"joint_position": q}, steps, agreement, before=6) is None
    tighter = {"joint_position": 1e-13, "tip_position": 0.0}  # 3e-12 is beyond 10 x 1e-13
    assert first_rounding_tie({"joint_position": q}, steps, tighter, before=10).step == 8


def _parting_rerun(log: mcaplog.LogData, step: int, *, on_boundary: bool):
    """The log's own run as its "rerun", parting from it at ``step`` (torques 1 N m apart),
    with the joint-1 measurement there put on a rounding boundary of the 1e-4 rad step or not."""
    rerun = copy.deepcopy(log.result)
    rerun.series["tau"][step:] += 1.0
    quantum = 1e-4
    q1 = rerun.series["q"][step, 0]
    boundary = (np.floor(q1 / quantum) + 0.5) * quantum
    rerun.series["q"][step, 0] = boundary if on_boundary else boundary + 0.25 * quantum
    return rerun


@pytest.mark.parametrize("on_boundary", [True, False], ids=["tie", "no_tie"])
def test_a_rerun_that_parts_at_a_rounding_tie_is_compared_before_it_else_restarted_rows_judge(
        logs, monkeypatch, on_boundary):
    """Without a tie the parting is judged by the rerun restarted at every logged state, which
    the fake parting rerun does not reach: the log is genuine, so ok, with the reason."""
    import afsmc.scenario.build as build_module

    log = logs("quantization")
    rerun = _parting_rerun(log, 600, on_boundary=on_boundary)
    monkeypatch.setattr(build_module, "run", lambda scn, **kw: rerun)
    report = validate_data(log, name="quantization")
    if on_boundary:
        assert report.verdict == "ok", report.table()
        assert "rounding boundary" in " ".join(report.notes)
        assert "rows before t = 0.3 s" in report.check("trajectory_tau").detail
    else:
        assert report.verdict == "ok", report.table()
        assert "restarted at every logged state agrees" in report.notes[-1]
        assert "parts from the log at t = 0.3 s" in report.notes[-1]


#: A move that ends at rest (a minimum-jerk move, then a hold) on a joint friction loss that
#: holds the joints still once the move is over: the stuck case of friction loss.
AT_REST = {"plant.joint_friction": [3.0, 3.0], "duration": 1.3,
           "trajectory": {"type": "minimum_jerk", "start": [1.0, 0.5], "goal": [1.2, 0.6],
                          "move_time": 1.0}}


@pytest.fixture(scope="module")
def at_rest(tmp_path_factory):
    scn = scenario_from_dict(paper_raw("afsmc80", **AT_REST), source="at_rest")
    logged = run_and_log(scn, tmp_path_factory.mktemp("rest") / "rest.mcap")
    assert logged.result.status == "ok"
    return scn, mcaplog.read(logged.path)


def _friction_forces(data: mcaplog.LogData) -> np.ndarray:
    """MuJoCo's friction force (N m, (n, 2)) at each logged state under the logged torques."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(data.model_xml)
    mj = mujoco.MjData(model)
    r, out = data.result, np.zeros((data.result.steps, 2))
    for k in range(r.steps):
        mj.qpos[:], mj.qvel[:], mj.ctrl[:2], mj.qfrc_applied[:] = r.q[k], r.qd[k], r.tau[k], \
            r.tau_ext[k]
        mujoco.mj_forward(model, mj)
        out[k] = mj.qfrc_constraint
    return out


def _deviation(scn, data: mcaplog.LogData, rows: np.ndarray):
    import mujoco

    from afsmc.check.analytic import AnalyticModel
    from afsmc.check.model_check import compare_model

    r, analytic = data.result, AnalyticModel.of_scenario(scn)
    return compare_model(mujoco.MjModel.from_xml_string(data.model_xml), analytic.params,
                         [(r.q[k], r.qd[k]) for k in rows], analytic=analytic,
                         torques=[(r.tau[k], r.tau_ext[k]) for k in rows])


def test_the_friction_loss_holds_the_joints_still_at_the_end_of_the_move_and_slides_in_it(
        at_rest):
    _, data = at_rest
    r, f = data.result, _friction_forces(data)
    moving = (r.t > 0.2) & (r.t < 0.8)
    assert np.abs(r.qd[moving]).min(axis=1).min() > 0.01
    assert np.allclose(np.abs(f[moving]), 3.0, atol=1e-6)  # sliding: the full friction loss
    stuck = (r.t > 1.1) & (np.abs(r.qd).max(axis=1) < 2e-3)
    assert stuck.sum() > 100
    assert np.abs(f[stuck]).min() < 2.0  # stuck: less than the friction loss holds the joint


def test_forward_dynamics_explains_a_friction_log_at_every_state_at_rest_and_in_motion(at_rest):
    scn, data = at_rest
    dev = _deviation(scn, data, np.arange(data.result.steps))
    assert dev.forward_dynamics <= 1e-8
    report = validate_data(data, name="at rest")
    assert report.verdict == "incomplete" and not report.failed, report.table()


@pytest.mark.parametrize("where", ["at_rest", "in_motion"])
def test_more_friction_than_declared_fails_forward_dynamics_at_rest_and_in_motion(at_rest,
                                                                                  where):
    scn, data = at_rest
    doctored = _with_model(data, 'name="q2" frictionloss="3"', 'name="q2" frictionloss="3.3"')
    t = data.result.t
    rows = np.flatnonzero(t > 1.1 if where == "at_rest" else (t > 0.2) & (t < 0.8))
    assert _deviation(scn, doctored, rows).forward_dynamics > 1e-4
    report = validate_data(doctored, name="more friction", trajectory=False)
    assert "forward_dynamics" in _failed(report)
