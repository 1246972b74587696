"""Every effect of the paper arm's scenarios runs on an arm from an MJCF too: the PUMA 560 with
joint damping, friction and armature in the true model only, control delay, measurement
quantization, substeps, nominal-kinematics feedback, and step and noise disturbances, on the
compiled engine as on the readable loop."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.scenario.build import build as build_arm
from afsmc.scenario.build import run as run_arm

from .helpers import arm_scenario

DT = 0.0005


def _scenario(duration: float = 0.2, **changes):
    return arm_scenario("puma_circle", duration=duration, **changes)


def test_joint_effects_are_in_the_true_model_only_added_to_the_files_own():
    bare = build_arm(_scenario())
    s = build_arm(_scenario(**{"plant.joint_damping": [1, 2, 3, 4, 5, 6],
                               "plant.joint_friction": 0.5, "plant.armature": 0.25}))
    true, nominal = s.plant.model, s.controller.nominal.model
    dof = s.plant.chain.dof
    np.testing.assert_allclose(true.dof_damping[dof], bare.plant.model.dof_damping[dof]
                               + [1, 2, 3, 4, 5, 6])
    np.testing.assert_allclose(true.dof_frictionloss[dof], 0.5)
    np.testing.assert_allclose(true.dof_armature[dof], bare.plant.model.dof_armature[dof] + 0.25)
    # the controller's model never contains them
    np.testing.assert_array_equal(nominal.dof_damping, bare.controller.nominal.model.dof_damping)
    np.testing.assert_array_equal(nominal.dof_armature, bare.controller.nominal.model.dof_armature)


def test_joint_damping_costs_the_law_tracking_it_does_not_model():
    plain = run_arm(_scenario(0.3))
    damped = run_arm(_scenario(0.3, **{"plant.joint_damping": 40.0}))
    assert plain.ok and damped.ok and damped.info["arm_engine"] == "compiled"
    late = slice(300, None)
    assert np.abs(damped.tau - plain.tau)[late].max() > 1.0  # the law pushes against it


def test_a_wrong_count_of_joint_effects_is_refused_naming_the_field():
    from afsmc.errors import UserError

    with pytest.raises(UserError, match=r"^plant.joint_damping: give one number or 6"):
        build_arm(_scenario(**{"plant.joint_damping": [1.0, 2.0]}))


def _compiled_is_readable(scn) -> tuple:
    """The run on the compiled engine and on the readable loop, held to each other."""
    fast, slow = run_arm(scn, engine="compiled"), run_arm(scn, engine="readable")
    assert fast.info["arm_engine"] == "compiled" and slow.info["arm_engine"] == "readable"
    assert (fast.status, fast.steps) == (slow.status, slow.steps)
    assert np.abs(fast.q - slow.q).max() < 1e-12
    assert np.abs(fast.tau - slow.tau).max() < 1e-9
    return fast, slow


def test_a_control_delay_applies_nothing_for_d_periods_then_the_delayed_command():
    r, _ = _compiled_is_readable(_scenario(0.1, **{"plant.control_delay": 3}))
    assert r.ok
    assert np.all(r.tau[:3] == 0.0) and np.abs(r.tau[3]).max() > 0.0
    prompt = run_arm(_scenario(0.1))
    assert np.abs(r.tau[3] - prompt.tau[0]).max() < 1e-9  # the command of step 0, at step 3


def test_quantization_is_what_the_controller_measures_not_what_the_log_keeps():
    fine = run_arm(_scenario(0.1, **{"noise.quantization": {"joint_position": 1e-14}}))
    plain = run_arm(_scenario(0.1), engine="readable")
    coarse, _ = _compiled_is_readable(_scenario(0.1, **{"noise.quantization": {
        "joint_position": 1e-3, "tip_position": 1e-3}}))
    assert fine.ok and coarse.ok
    assert np.abs(fine.tau - plain.tau).max() < 1e-6
    assert np.abs(coarse.tau - plain.tau).max() > 1e-3
    # the record keeps the true, unquantized joint angles
    assert np.any(np.abs(coarse.q / 1e-3 - np.round(coarse.q / 1e-3)) > 1e-3)


def test_substeps_step_the_plant_at_a_fraction_of_the_control_period():
    s = build_arm(_scenario(**{"plant.substeps": 4}))
    assert s.plant.model.opt.timestep == pytest.approx(DT / 4)
    r, _ = _compiled_is_readable(_scenario(0.2, **{"plant.substeps": 4}))
    assert r.ok and r.info["substeps"] == 4
    assert np.linalg.norm(r.e, axis=1)[200:].max() < 5e-3


def test_nominal_kinematics_feedback_tracks_the_wrong_point_on_a_misestimated_arm():
    sensor = run_arm(_scenario(0.5))
    fk, _ = _compiled_is_readable(_scenario(0.5, **{"controller.feedback": "nominal_fk"}))
    assert sensor.ok and fk.ok and fk.info["feedback"] == "nominal_fk"
    late = slice(600, None)
    # the nominal lengths are 1.05 of the true ones: the law puts its model's tool on the path
    assert np.linalg.norm(fk.e, axis=1)[late].min() > 5 * np.linalg.norm(sensor.e,
                                                                        axis=1)[late].max()


def test_step_and_noise_disturbances_act_at_the_tool_as_declared():
    r = run_arm(_scenario(0.1, disturbance=[{"type": "step", "value": [0, 0, 30], "t0": 0.05},
                                            {"type": "noise", "sigma": [2.0, 0.0, 0.0]}]))
    assert r.ok
    before, after = r.t < 0.05 - 1e-12, r.t >= 0.05 - 1e-12
    np.testing.assert_array_equal(r.series["F_ext"][before, 2], 0.0)
    np.testing.assert_array_equal(r.series["F_ext"][after, 2], -30.0)
    assert 1.5 < r.series["F_ext"][:, 0].std() < 2.5
    np.testing.assert_array_equal(r.series["F_ext"][:, 1], 0.0)
    again = run_arm(_scenario(0.1, disturbance=[{"type": "step", "value": [0, 0, 30],
                                                 "t0": 0.05},
                                                {"type": "noise", "sigma": [2.0, 0.0, 0.0]}]))
    np.testing.assert_array_equal(again.series["F_ext"], r.series["F_ext"])  # same seed


def test_a_batch_member_with_the_loop_effects_is_bit_for_bit_the_same_run_alone():
    from afsmc.scenario.runs import run_batch as run_arm_batch

    scns = [_scenario(0.1, **{"plant.control_delay": 2, "plant.substeps": 2,
                              "noise.quantization": {"joint_position": 1e-4}}),
            _scenario(0.1, **{"plant.substeps": 2, "controller.feedback": "nominal_fk",
                              "nominal.mass_scale": 0.9})]
    for member, scn in zip(run_arm_batch(scns), scns, strict=True):
        alone = run_arm(scn, engine="compiled")
        assert member.ok and alone.ok
        for key in ("q", "qd", "tau", "x", "F", "s"):
            assert np.array_equal(member.series[key], alone.series[key]), key
