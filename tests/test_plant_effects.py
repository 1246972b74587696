"""Effects beyond eq. (1): rod links, armature, viscous damping, friction loss, control delay,
measurement quantization. MuJoCo and the analytic model must agree where the model has them."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import build_model
from afsmc.arm.params import TABLE1_TRUE, InvalidParameter, Payload, PlantEffects
from afsmc.errors import UserError
from afsmc.scenario.build import build, run
from afsmc.sim.plant import AnalyticPlant, MujocoPlant

from .conftest import random_states
from .helpers import shipped

RODS = PlantEffects(links="rod")
ALL_ANALYTIC = PlantEffects(joint_damping=(3.0, 1.5), armature=(0.2, 0.05), links="rod")


@pytest.mark.parametrize("effects", [RODS, PlantEffects(armature=(0.3, 0.1)), ALL_ANALYTIC],
                         ids=["rods", "armature", "rods_armature_damping"])
@pytest.mark.parametrize("payload", [None, Payload(1.5, (0.1, 0.0))], ids=["bare", "payload"])
def test_mujoco_mass_matrix_bias_and_passive_forces_equal_the_analytic_model(effects, payload):
    model = build_model(TABLE1_TRUE, effects=effects, payload=payload)
    data = mujoco.MjData(model)
    M_mj = np.zeros((2, 2))
    for q, qd in random_states(30, seed=3):
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M_mj)
        M = dyn.mass_matrix(q, TABLE1_TRUE, payload, effects=effects)
        assert np.abs(M_mj - M).max() < 1e-8 * np.abs(M).max()
        assert np.allclose(data.qfrc_bias, dyn.bias(q, qd, TABLE1_TRUE, payload, effects=effects),
                           rtol=1e-10, atol=1e-9)
        assert np.allclose(data.qfrc_passive, dyn.passive_force(qd, effects), atol=1e-12)


def test_a_rod_link_two_about_the_elbow_has_the_inertia_of_a_rod_about_its_end():
    M = dyn.mass_matrix(np.array([0.3, 1.1]), TABLE1_TRUE, effects=RODS)
    assert M[1, 1] == pytest.approx(TABLE1_TRUE.m2 * TABLE1_TRUE.L2**2 / 3.0)


def test_rod_gravity_is_the_gradient_of_the_rod_potential_energy():
    q, h = np.array([0.4, 0.9]), 1e-6
    grad = [(dyn.potential_energy(q + h * e, TABLE1_TRUE, effects=RODS)
             - dyn.potential_energy(q - h * e, TABLE1_TRUE, effects=RODS)) / (2 * h)
            for e in np.eye(2)]
    assert np.allclose(dyn.gravity(q, TABLE1_TRUE, effects=RODS), grad, rtol=1e-7)


def test_without_effects_the_functions_give_the_point_mass_results():
    for q, qd in random_states(10):
        for f in (dyn.mass_matrix, dyn.gravity):
            assert np.array_equal(f(q, TABLE1_TRUE), f(q, TABLE1_TRUE, effects=PlantEffects()))
        assert np.array_equal(dyn.bias(q, qd, TABLE1_TRUE),
                              dyn.bias(q, qd, TABLE1_TRUE, effects=PlantEffects()))


def _free_swing(plant, steps: int, tau: np.ndarray | None = None) -> list[np.ndarray]:
    plant.reset(np.array([0.3, 1.0]), np.array([0.5, -1.0]))
    out = []
    for _ in range(steps):
        plant.step(np.zeros(2) if tau is None else tau, np.zeros(2))
        out.append(plant.observe().q)
    return out


def test_mujoco_and_analytic_plants_swing_the_same_with_rods_armature_and_damping():
    kw = {"timestep": 5e-4, "effects": ALL_ANALYTIC}
    q_mj = _free_swing(MujocoPlant(TABLE1_TRUE, **kw), 2000)
    q_an = _free_swing(AnalyticPlant(TABLE1_TRUE, **kw), 2000)
    assert np.abs(np.array(q_mj) - np.array(q_an)).max() < 1e-9
    assert np.abs(q_mj[-1] - q_mj[0]).max() > 0.1  # it did swing


def test_damping_dissipates_energy_and_without_it_energy_is_kept():
    def energy_trace(effects):
        plant = AnalyticPlant(TABLE1_TRUE, timestep=5e-4, effects=effects)
        plant.reset(np.array([0.3, 1.0]), np.zeros(2))
        energies = []
        for _ in range(2000):
            plant.step(np.zeros(2), np.zeros(2))
            energies.append(dyn.kinetic_energy(plant.q, plant.qd, TABLE1_TRUE, effects=effects)
                            + dyn.potential_energy(plant.q, TABLE1_TRUE, effects=effects))
        return np.array(energies)

    kept = energy_trace(RODS)
    lost = energy_trace(PlantEffects(joint_damping=(2.0, 2.0), links="rod"))
    assert np.ptp(kept) < 1e-6 * np.abs(kept).max()
    assert np.all(np.diff(lost) <= 1e-9) and lost[-1] < lost[0] - 1.0


def test_friction_loss_holds_a_joint_against_a_torque_below_it_and_the_analytic_plant_refuses():
    q0 = np.array([0.3, 1.0])
    G = dyn.gravity(q0, TABLE1_TRUE)
    push = G + np.array([0.0, 1.0])  # 1 N m beyond gravity on the elbow
    still = MujocoPlant(TABLE1_TRUE, timestep=5e-4,
                        effects=PlantEffects(joint_friction=(0.0, 5.0)))
    free = MujocoPlant(TABLE1_TRUE, timestep=5e-4)
    for plant in (still, free):
        plant.reset(q0, np.zeros(2))
        for _ in range(400):
            plant.step(dyn.gravity(plant.observe().q, TABLE1_TRUE) + push - G, np.zeros(2))
    assert abs(still.observe().q[1] - q0[1]) < 0.1 * abs(free.observe().q[1] - q0[1])
    with pytest.raises(ValueError, match="friction"):
        AnalyticPlant(TABLE1_TRUE, timestep=5e-4, effects=PlantEffects(joint_friction=(1, 1)))
    with pytest.raises(UserError, match=r"plant\.joint_friction"):
        build(shipped("paper/step1_smc.yaml", duration=0.1, **{
            "plant.joint_friction": [1.0, 1.0], "plant.backend": "analytic"}))


def test_negative_damping_and_unknown_link_models_are_refused():
    with pytest.raises(InvalidParameter, match="joint_damping"):
        PlantEffects(joint_damping=(-1.0, 0.0))
    with pytest.raises(UserError, match=r"plant\.joint_damping"):
        shipped("paper/step1_smc.yaml", **{"plant.joint_damping": [-1.0, 0.0]})
    with pytest.raises(UserError, match=r"plant\.links"):
        shipped("paper/step1_smc.yaml", **{"plant.links": "spring"})


def test_a_delayed_torque_is_the_one_computed_d_periods_earlier_and_zero_before():
    d = 3
    scn = shipped("paper/step1_smc.yaml", duration=0.05, **{"plant.control_delay": d})
    r = run(scn)
    assert r.ok
    assert np.all(r.tau[:d] == 0.0)
    nominal = build(scn).controller.nominal.params
    for k in range(d, r.steps - 1, 7):  # tau = J_hat(q)^T F of the step that computed it
        J = kin.jacobian(r.q[k - d], nominal)
        assert np.allclose(r.tau[k], J.T @ r.F[k - d], rtol=1e-12, atol=1e-9)


def test_the_controller_sees_quantized_positions_within_half_a_step_of_the_truth():
    q_step, x_step = 1e-3, 1e-4
    setup = build(shipped("paper/step1_smc.yaml", duration=0.02, **{
        "noise.quantization.joint_position": q_step, "noise.quantization.tip_position": x_step}))
    seen = []
    inner = setup.controller.step

    def spy(**kw):
        seen.append((kw["q"].copy(), kw["x"].copy()))
        return inner(**kw)

    setup.controller.step = spy  # type: ignore[method-assign]
    from afsmc.sim.simulate import simulate

    r = simulate(**setup.simulate_kwargs())
    assert len(seen) == r.steps
    q_seen, x_seen = np.array([s[0] for s in seen]), np.array([s[1] for s in seen])
    assert np.allclose(q_seen / q_step, np.round(q_seen / q_step), atol=1e-6)
    assert np.allclose(x_seen / x_step, np.round(x_seen / x_step), atol=1e-6)
    assert np.abs(q_seen - r.q).max() <= 0.5 * q_step + 1e-12
    assert np.abs(x_seen - r.x).max() <= 0.5 * x_step + 1e-12
    assert np.abs(x_seen - r.x).max() > 0.1 * x_step  # it did quantize


def test_a_sweep_with_plant_effects_gives_the_rows_each_run_gives_alone():
    """The batch model carries no damping, armature or rods: such samples run alone (on the
    compiled single-run path, with the plant's own model), never silently without the effect."""
    from afsmc.scenario.files import read_yaml
    from afsmc.scenario.shipped import scenario_path
    from afsmc.sweep.execute import run_sample, run_samples
    from afsmc.sweep.file import Sample

    raw = read_yaml(scenario_path("paper/step1_smc.yaml"))
    samples = []
    for i, extra in enumerate([{}, {"joint_damping": [2.0, 2.0]}, {"armature": [0.5, 0.5]},
                               {"links": "rod"}]):
        scn = dict(raw, name=f"fx{i}", duration=0.3, plant=dict(raw.get("plant", {}), **extra))
        samples.append(Sample(i, "fx", {}, scn))
    together = run_samples(samples)
    alone = [run_sample(s) for s in samples]
    for a, b in zip(together, alone, strict=True):
        assert a["status"] == b["status"] == "ok"
        assert a["rms_e"] == b["rms_e"] and a["max_abs_tau"] == b["max_abs_tau"]
    assert len({r["rms_e"] for r in together}) == 4  # each effect changed the run


ODD_ARM = TABLE1_TRUE.replace(L1=1.3, L2=0.7, m1=2.5, m2=6.0)  # no unit length hides a factor


def test_a_rod_link_one_has_the_inertia_of_a_rod_about_the_shoulder():
    """With q2 = 0 and link 2 massless in effect (m2 -> tiny), M11 = m1 L1^2 / 3 for a rod."""
    arm = ODD_ARM.replace(m2=1e-12)
    M = dyn.mass_matrix(np.array([0.3, 0.0]), arm, effects=RODS)
    assert M[0, 0] == pytest.approx(arm.m1 * arm.L1**2 / 3.0, rel=1e-9)
    G = dyn.gravity(np.array([0.0, 0.0]), arm, effects=RODS)
    assert G[0] == pytest.approx(arm.m1 * arm.g * arm.L1 / 2.0, rel=1e-9)  # mass at L1 / 2


@pytest.mark.parametrize("payload", [None, Payload(1.5, (0.1, -0.05))], ids=["bare", "payload"])
def test_forward_dynamics_is_eq_1_with_the_effects_and_the_payload(payload):
    rng = np.random.default_rng(3)
    for q, qd in random_states(20, seed=4):
        tau = rng.uniform(-50, 50, 2)
        for effects in (None, ALL_ANALYTIC):
            M = dyn.mass_matrix(q, ODD_ARM, payload, effects=effects)
            h = dyn.bias(q, qd, ODD_ARM, payload, effects=effects)
            d = np.zeros(2) if effects is None else np.array(effects.joint_damping)
            expected = np.linalg.solve(M, tau - h - d * qd)
            got = dyn.forward_dynamics(q, qd, tau, ODD_ARM, payload, effects=effects)
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
        assert dyn.passive_force(qd).shape == (2,) and not dyn.passive_force(qd).any()
    with pytest.raises(ValueError, match=r"^joint_friction: "):
        dyn.forward_dynamics(q, qd, tau, ODD_ARM, effects=PlantEffects(joint_friction=(0.1, 0)))


def test_the_coriolis_matrix_of_rods_gives_their_velocity_terms_and_a_skew_mdot_minus_2v():
    h = 1e-7
    for q, qd in random_states(20, seed=5):
        V = dyn.coriolis_matrix(q, qd, ODD_ARM, effects=ALL_ANALYTIC)
        np.testing.assert_allclose(V @ qd, dyn.velocity_terms(q, qd, ODD_ARM,
                                                              effects=ALL_ANALYTIC), atol=1e-10)
        Mdot = (dyn.mass_matrix(q + h * qd, ODD_ARM, effects=ALL_ANALYTIC)
                - dyn.mass_matrix(q - h * qd, ODD_ARM, effects=ALL_ANALYTIC)) / (2 * h)
        S = Mdot - 2 * V
        np.testing.assert_allclose(S, -S.T, atol=1e-6)
