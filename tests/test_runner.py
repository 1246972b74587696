"""The closed loop: convergence, robustness, chattering, recording semantics, failure modes."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.metrics import total_variation
from afsmc.scenario.build import build, run
from afsmc.sim.plant import rk4_step

from .helpers import ALL_CONTROLLER_SCENARIOS, shipped

TRUE_AS_NOMINAL = {"nominal.L1": 1.0, "nominal.L2": 0.8, "nominal.m1": 5.0, "nominal.m2": 4.0}


@pytest.mark.parametrize("name", ["smc36", "afsmc80"])
def test_with_a_perfect_model_and_no_disturbance_the_error_converges_to_zero(name):
    result = run(
        shipped(ALL_CONTROLLER_SCENARIOS[name], duration=4.0, disturbance=[], **TRUE_AS_NOMINAL)
    )
    assert result.ok
    e0 = np.abs(result.e[0]).max()
    late = np.abs(result.e[result.t >= 3.0]).max()
    assert late < 1e-2 * e0  # below 1 % of the 2 cm initial error ...
    assert late < 1e-4  # ... and under 0.1 mm


def test_smooth_afsmc80_with_a_perfect_model_keeps_converging_below_a_micrometre():
    result = run(
        shipped(
            ALL_CONTROLLER_SCENARIOS["afsmc80"],
            duration=8.0,
            disturbance=[],
            **TRUE_AS_NOMINAL,
            **{"controller.gamma_mode": "tanh"},
        )
    )
    window = [np.abs(result.e[(result.t >= a) & (result.t < a + 1)]).max() for a in range(2, 8)]
    assert all(later < earlier for earlier, later in itertools.pairwise(window))
    assert window[-1] < 1e-6


#: max |e| (m) over 3 s <= t <= 6 s under Table 1 uncertainty and the paper's disturbance, about
#: twice what each law gave when measured (MuJoCo 3.x, RK4, dt 0.5 ms): smc 2.80e-4,
#: smc19 2.35e-4, computed_torque 2.26e-4, fsmc 1.60e-4, afsmc61 1.19e-4, afsmc80 6.71e-5,
#: smc_boundary 3.48e-5, shahnazi 1.74e-5, super_twisting 1.10e-7; osc 6.96e-3 (no robust or
#: integral term: the 5 N disturbance over its stiffness, 5 N / (150 1/s^2 x ~5 kg) ~ 7 mm).
LATE_ERROR_BOUND = {
    "smc36": 6e-4, "smc19": 5e-4, "computed_torque": 5e-4, "fsmc": 3.5e-4, "afsmc61": 2.5e-4,
    "afsmc80": 1.5e-4, "smc_boundary": 7e-5, "shahnazi": 3.5e-5, "super_twisting": 2.5e-7,
    "osc": 1.4e-2,
}


@pytest.mark.parametrize("name", sorted(ALL_CONTROLLER_SCENARIOS))
def test_every_controller_keeps_its_measured_late_error_under_table1_uncertainty(name):
    result = run(shipped(ALL_CONTROLLER_SCENARIOS[name], duration=6.0))
    assert result.ok, result.message
    late = np.abs(result.e[result.t >= 3.0]).max()
    assert late < LATE_ERROR_BOUND[name], late


def test_sgn_switching_chatters_and_the_fuzzy_laws_do_not():
    tv = {}
    for name in ("smc36", "fsmc", "afsmc61", "afsmc80"):
        result = run(shipped(ALL_CONTROLLER_SCENARIOS[name], duration=4.0))
        tv[name] = total_variation(result.tau[result.t >= 2.0]).sum()
    for smooth in ("fsmc", "afsmc61", "afsmc80"):
        assert tv["smc36"] > 50 * tv[smooth], tv


def test_a_record_holds_the_state_at_t_k_and_the_torque_held_over_the_step():
    """On the analytic plant one RK4 step from row k under tau_k + tau_ext_k gives row k+1."""
    scn = shipped(
        ALL_CONTROLLER_SCENARIOS["afsmc80"], duration=0.2, **{"plant.backend": "analytic"}
    )
    result = run(scn)
    from afsmc.scenario.sources import true_params

    arm = true_params(scn)

    def accel(q, qd, tau):
        return np.linalg.solve(dyn.mass_matrix(q, arm), tau - dyn.bias(q, qd, arm))

    for k in range(0, result.steps - 1, 37):
        q, qd = rk4_step(
            accel, result.q[k], result.qd[k], result.tau[k] + result.tau_ext[k], scn.dt
        )
        np.testing.assert_allclose(q, result.q[k + 1], atol=1e-13)
        np.testing.assert_allclose(qd, result.qd[k + 1], atol=1e-11)
    # row k holds the tip of the state of row k and X_d(t_k) of the scenario's circle, so
    # e_k = X(q_k) - X_d(k dt) from the geometry, independent of how the runner stored them
    traj = scn.trajectory
    a = 2 * np.pi / traj.period * (np.arange(result.steps) * scn.dt) + traj.phase
    x_des = np.asarray(traj.centre) + traj.radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    tips = np.array([kin.tip_position(q, arm) for q in result.q])
    np.testing.assert_allclose(result.x, tips, atol=1e-12)
    np.testing.assert_allclose(result.x_des, x_des, atol=1e-12)
    np.testing.assert_allclose(result.e, tips - x_des, atol=1e-12)
    for k in range(0, result.steps, 53):
        np.testing.assert_allclose(result.xd[k], kin.jacobian(result.q[k], arm) @ result.qd[k],
                                   atol=1e-12)


def test_the_papers_disturbance_acts_as_minus_t_dx_at_the_tip():
    scn = shipped(ALL_CONTROLLER_SCENARIOS["smc36"], duration=1.0)
    result = run(scn)
    t = result.t
    np.testing.assert_allclose(result.F_ext, -5.0 * np.sin(t)[:, None] * np.ones(2))
    arm = build(scn).plant.true_params
    for k in (0, 500, 1999):
        J = kin.jacobian(result.q[k], arm)
        np.testing.assert_allclose(result.tau_ext[k], J.T @ result.F_ext[k], atol=1e-10)


def test_step_and_noise_disturbances_act_at_the_tip_as_declared():
    dist = [{"type": "step", "value": [0.0, 30.0], "t0": 0.05},
            {"type": "noise", "sigma": [2.0, 0.0]}]
    result = run(shipped(ALL_CONTROLLER_SCENARIOS["smc36"], duration=0.1, disturbance=dist))
    assert result.ok
    before, after = result.t < 0.05 - 1e-12, result.t >= 0.05 - 1e-12
    np.testing.assert_array_equal(result.F_ext[before, 1], 0.0)
    np.testing.assert_array_equal(result.F_ext[after, 1], -30.0)
    assert 1.5 < result.F_ext[:, 0].std() < 2.5
    again = run(shipped(ALL_CONTROLLER_SCENARIOS["smc36"], duration=0.1, disturbance=dist))
    np.testing.assert_array_equal(again.F_ext, result.F_ext)  # the same seed, the same draws


def test_torque_limits_clip_the_applied_torque():
    result = run(
        shipped(
            ALL_CONTROLLER_SCENARIOS["smc36"], duration=0.5, **{"plant.torque_limit": [150.0, 60.0]}
        )
    )
    assert np.all(np.abs(result.tau) <= [150.0, 60.0])
    assert np.any(np.abs(result.tau[:, 0]) == 150.0)


def test_gains_far_too_small_end_the_run_as_failed_without_an_exception():
    result = run(
        shipped(
            ALL_CONTROLLER_SCENARIOS["computed_torque"],
            duration=10.0,
            **{
                "controller.Kp": [1e-3, 1e-3],
                "controller.Kd": [1e-3, 1e-3],
                "nominal.m1": 0.5,
                "nominal.m2": 0.5,
                "max_error": 0.05,
            },
        )
    )
    assert result.status == "failed"
    assert "tracking error" in result.message
    assert result.steps < 20001
    assert result.events[-1].kind == "status" and result.events[-1].level == "error"


def test_substeps_split_the_control_period_into_physics_steps():
    scn = shipped(
        ALL_CONTROLLER_SCENARIOS["afsmc80"], duration=1.0, dt=0.001, **{"plant.substeps": 4}
    )
    setup = build(scn)
    assert setup.plant.model.opt.timestep == pytest.approx(0.00025)
    result = run(scn)
    assert result.ok and result.steps == 1001


def test_sensor_noise_comes_from_the_seed_only():
    def go(seed):
        return run(
            shipped(
                ALL_CONTROLLER_SCENARIOS["afsmc80"],
                duration=0.5,
                seed=seed,
                **{"noise.tip_position": 1e-4},
            )
        )

    a, b, c = go(1), go(1), go(2)
    np.testing.assert_array_equal(a.tau, b.tau)
    assert not np.array_equal(a.tau, c.tau)


def test_nominal_kinematics_feedback_leaves_a_kinematic_offset_the_tip_sensor_does_not():
    sensor = run(shipped(ALL_CONTROLLER_SCENARIOS["afsmc80"], duration=4.0))
    fk = run(
        shipped(
            ALL_CONTROLLER_SCENARIOS["afsmc80"],
            duration=4.0,
            **{"controller.feedback": "nominal_fk"},
        )
    )
    late = sensor.t >= 2.0
    assert np.abs(fk.e[late]).max() > 100 * np.abs(sensor.e[late]).max()
    assert np.abs(fk.e[late]).max() > 0.01  # L1, L2 are off by 0.1 m each


def test_a_start_at_the_elbow_singularity_fails_cleanly():
    result = run(
        shipped(ALL_CONTROLLER_SCENARIOS["afsmc80"], duration=1.0, **{"initial.q": [0.3, 0.0]})
    )
    assert result.status == "failed"
    assert "singular" in result.message


def test_nominal_kinematics_feedback_reads_the_controllers_nominal_model_not_the_truth():
    from afsmc.arm import kinematics as kin
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    scn = shipped(ALL_CONTROLLER_SCENARIOS["smc36"], duration=0.01,
                  **{"controller.feedback": "nominal_fk"})
    setup = build(scn)
    seen = []
    step = setup.controller.step

    def spy(**kw):
        seen.append((kw["q"].copy(), kw["x"].copy()))
        return step(**kw)

    setup.controller.step = spy  # type: ignore[method-assign]
    simulate(**setup.simulate_kwargs())
    for q, x in seen:
        nominal = setup.controller.nominal.params
        np.testing.assert_allclose(x, kin.tip_position(q, nominal), atol=1e-15)
        assert np.abs(x - kin.tip_position(q, setup.plant.true_params)).max() > 1e-3


def test_a_programming_error_in_a_law_is_raised_not_recorded_as_a_failed_run():
    import pytest

    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    setup = build(shipped(ALL_CONTROLLER_SCENARIOS["smc36"], duration=0.01))

    def broken(**kw):
        raise ValueError("shapes (2,) and (3,) not aligned")

    setup.controller.step = broken  # type: ignore[method-assign]
    with pytest.raises(ValueError, match="not aligned"):
        simulate(**setup.simulate_kwargs())
