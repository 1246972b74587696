"""Any arm closed by a task-space law on its nominal MuJoCo model: the model, the posture term,
the regularisation, 3-D paths and closed-loop runs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm.chain import Chain, arm_source
from afsmc.arm.estimate import PAYLOAD_BODY, Misestimate, Payload3, arm_spec
from afsmc.arm.params import TABLE1_TRUE
from afsmc.arm.task_model import NominalArm
from afsmc.control.base import per_axis
from afsmc.control.registry import REGISTRY
from afsmc.sim.loop import python_loop
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.paths import Circle3, FigureEight3, HoldPoint, plane_basis
from afsmc.sim.plant import MjcfPlant
from afsmc.sim.trajectories import Circle, MinimumJerk


def _nominal(name: str, **scales) -> NominalArm:
    source = arm_source(name)
    model = arm_spec(source, misestimate=Misestimate(**scales)).compile()
    return NominalArm(model, Chain.of(model, source.tool))


def _is_the_closed_form(nominal: NominalArm, params, seed: int) -> None:
    """MuJoCo's task model of the two-link MJCF is eq. (11)-(12) of ``params`` at random
    states (to 1e-7: the file's 1e-9 kg m^2 inertias)."""
    rng = np.random.default_rng(seed)
    for _ in range(20):
        q = np.array([rng.uniform(-3, 3), rng.uniform(0.3, 2.8)])
        qd = rng.uniform(-2, 2, 2)
        tm = nominal.at(q, qd)
        J, M_x, H_x = dyn.task_space_model(q, qd, params)
        np.testing.assert_allclose(tm.J, J, atol=1e-12)
        np.testing.assert_allclose(tm.M_x, M_x, rtol=1e-7)
        np.testing.assert_allclose(tm.H_x, H_x, rtol=1e-7, atol=1e-7)


def test_the_mujoco_task_model_of_the_paper_arm_is_the_closed_form_of_eq_11_12():
    _is_the_closed_form(_nominal("two_link_elbow"), TABLE1_TRUE, 0)


def test_table_1s_nominal_is_the_two_link_arms_nominal_written_per_body():
    """L1 and L2 mis-estimated by different factors (1.1 and 1.125), the masses too: per-body
    scales of the MJCF give the closed forms of the paper's nominal model."""
    from afsmc.arm.params import TABLE1_NOMINAL

    nominal = _nominal("two_link_elbow",
                       body_length_scale=(("link1", 1.1), ("link2", 1.125)),
                       body_mass_scale=(("link1", 0.9), ("link2", 0.875)))
    _is_the_closed_form(nominal, TABLE1_NOMINAL, 5)
    plain = _nominal("two_link_elbow", length_scale=1.1)  # one global scale: L2 would be 0.88
    q = np.array([0.4, 1.1])
    assert np.abs(plain.at(q, np.zeros(2)).J - dyn.task_space_model(
        q, np.zeros(2), TABLE1_NOMINAL)[0]).max() > 1e-3


def test_the_posture_term_produces_no_task_acceleration():
    nominal = _nominal("puma560")
    rng = np.random.default_rng(1)
    tm = nominal.at(rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6))
    tau = rng.normal(size=6)
    # x'' = J M^-1 (N^T tau): zero for the dynamically consistent projector
    np.testing.assert_allclose(tm.J @ np.linalg.solve(tm.M, tm.N_T @ tau), 0, atol=1e-10)
    assert np.linalg.matrix_rank(tm.N_T, tol=1e-8) == 3  # n - m directions left free


def test_the_pseudo_inverse_acts_at_a_singular_pose_and_says_so():
    nominal = _nominal("two_link_elbow")
    assert not nominal.at(np.array([0.3, 1.2]), np.zeros(2)).regularised
    tm = nominal.at(np.array([0.3, 1e-4]), np.zeros(2))  # stretched out: J loses rank
    assert tm.regularised and tm.sigma_min < 1e-3
    assert np.all(np.isfinite(tm.M_x)) and np.abs(tm.M_x).max() < 1e4


def test_a_length_scale_makes_the_nominal_jacobian_wrong_as_in_the_paper():
    q = np.array([0.2, 0.7, -1.1, 0.3, 0.5, 0.1])
    J_true = _nominal("puma560").at(q, np.zeros(6)).J
    J_hat = _nominal("puma560", length_scale=1.05).at(q, np.zeros(6)).J
    np.testing.assert_allclose(J_hat, 1.05 * J_true, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("path", [
    Circle3((0.5, 0.2, 0.4), (0.0, 0.0, 1.0), 0.1, 4.0, 0.3),
    Circle3((0.5, 0.2, 0.4), (1.0, 1.0, 0.5), 0.1, 3.0),
    FigureEight3((0.5, 0.0, 0.4), (0.0, 1.0, 0.0), (0.1, 0.05), 5.0),
    MinimumJerk((0.5, 0.0, 0.4), (0.3, 0.2, 0.6), 2.0, 0.5),
])
def test_a_3d_path_has_the_derivatives_it_reports(path):
    t = np.linspace(0.6, 2.4, 7)
    h = 1e-5
    _, xd, xdd = path.sample(t)
    xp, xdp, _ = path.sample(t + h)
    xm, xdm, _ = path.sample(t - h)
    np.testing.assert_allclose(xd, (xp - xm) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(xdd, (xdp - xdm) / (2 * h), atol=1e-6)


def test_a_3d_circle_lies_in_its_plane_at_its_radius():
    normal = np.array([1.0, -2.0, 0.5])
    x, _, _ = Circle3((0.5, 0.2, 0.4), tuple(normal), 0.15, 2.0).sample(np.linspace(0, 2, 50))
    d = x - [0.5, 0.2, 0.4]
    np.testing.assert_allclose(d @ normal, 0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 0.15, rtol=1e-12)
    u, v = plane_basis((0, 0, 1))
    np.testing.assert_array_equal(np.stack([u, v]), [[1, 0, 0], [0, 1, 0]])


def test_a_gain_is_one_number_for_every_axis_or_one_per_axis():
    np.testing.assert_array_equal(per_axis(30, 3, "lambda"), [30, 30, 30])
    with pytest.raises(ValueError, match="lambda: give one number or 3"):
        per_axis([30, 40], 3, "lambda")


def _run(name, law_name, q0, duration, *, payload=None, events=(), path=None, **spec):
    source = arm_source(name)
    plant = MjcfPlant(source, timestep=0.0005, payload=payload)
    nominal = _nominal(name, mass_scale=0.85, length_scale=1.05)
    q0 = np.asarray(q0, dtype=float)
    plant.reset(q0, np.zeros(q0.size))
    x0 = plant.observe()[2]
    m = plant.chain.m
    if path is None:
        path = (Circle3(tuple(x0 - [0.1, 0, 0]), (0, 0, 1), 0.1, 4.0) if m == 3
                else Circle(tuple(x0 - [0.1, 0]), 0.1, 4.0))
    Law = REGISTRY[law_name]
    law = Law.from_spec(Law.Spec(type=law_name, **spec), nominal=nominal, dt=0.0005,
                        posture=q0)
    return python_loop(plant=plant, controller=law, trajectory=path, duration=duration,
                       dt=0.0005, q0=q0, qd0=np.zeros(q0.size), events=events)


PUMA_Q0 = [0.0, 0.6, -2.8, 0.0, -0.6, 0.0]
UR5E_Q0 = [0.0, -1.2, 1.6, -1.9, -1.57, 0.0]


def test_afsmc80_tracks_a_3d_circle_on_the_puma_with_a_wrong_model_and_an_unknown_payload():
    r = _run("puma560", "afsmc80", PUMA_Q0, 1.0, payload=Payload3(1.0, (0, 0, 0.05)))
    assert r.ok, r.message
    assert r.q.shape == (2001, 6) and r.x.shape == (2001, 3) and r.terms["nullspace"].shape[1] == 6
    assert np.linalg.norm(r.e, axis=1)[1000:].max() < 1e-3


def test_afsmc80_beats_computed_torque_on_the_ur5e_with_an_unknown_payload():
    payload = Payload3(1.0, (0, 0, 0.05))
    robust = _run("ur5e", "afsmc80", UR5E_Q0, 0.6, payload=payload)
    plain = _run("ur5e", "computed_torque", UR5E_Q0, 0.6, payload=payload)
    assert robust.ok
    err = [np.linalg.norm(r.e, axis=1)[600:].max() for r in (robust, plain)]
    assert err[0] < 1e-3 < err[1]


def test_the_posture_term_holds_the_redundant_joint_of_the_three_link_arm():
    q0 = [0.6, 0.6, 0.6]
    start = MjcfPlant(arm_source("three_link"), timestep=0.0005)
    start.reset(np.array(q0), np.zeros(3))
    hold = HoldPoint(tuple(start.observe()[2]))
    held = _run("three_link", "afsmc80", q0, 1.0, path=hold)
    free = _run("three_link", "afsmc80", q0, 1.0, path=hold, nullspace={"kp": 0, "kd": 0})
    drift = [np.abs(r.q[-1] - q0).max() for r in (held, free)]
    assert held.ok and np.linalg.norm(held.e, axis=1).max() < 1e-3
    assert drift[0] < 0.5 * drift[1]


def test_a_grasp_mid_run_changes_the_plant_as_a_model_built_with_the_payload():
    source = arm_source("ur5e")
    plant = MjcfPlant(source, timestep=0.0005)
    plant.reset(np.array(UR5E_Q0), np.zeros(6))
    payload = Payload3(2.0, (0.01, 0.0, 0.05))
    plant.set_payload(payload)
    built = arm_spec(source, payload=payload).compile()
    data = mujoco.MjData(built)
    data.qpos[:] = UR5E_Q0
    mujoco.mj_forward(built, data)
    np.testing.assert_allclose(plant.data.qfrc_bias, data.qfrc_bias, rtol=1e-12)
    assert plant.model.body(PAYLOAD_BODY).mass[0] == 2.0
    r = _run("puma560", "afsmc80", PUMA_Q0, 0.3, events=(PayloadEvent(0.1, payload),))
    assert [e.kind for e in r.events][:1] == ["grasp"] and r.events[0].step == 200


#: max |e| after 0.25 s; osc has no robust nor integral term: the nominal model's 15 % mass
#: error sags the tool by the gravity it leaves out over its stiffness (5 mm measured)
PUMA_CIRCLE_ERROR = {"osc": 1e-2}


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_arm_law_tracks_a_3d_circle_on_the_puma_with_its_defaults(name):
    r = _run("puma560", name, PUMA_Q0, 0.5)
    assert r.ok, r.message
    assert np.linalg.norm(r.e, axis=1)[500:].max() < PUMA_CIRCLE_ERROR.get(name, 3e-3)


def test_on_the_puma_smc36_chatters_and_the_fuzzy_smc_does_not():
    chatter = {name: np.abs(np.diff(_run("puma560", name, PUMA_Q0, 0.3).tau, axis=0)).mean()
               for name in ("smc36", "fsmc")}
    assert chatter["smc36"] > 100 * chatter["fsmc"]


def test_the_arm_plant_of_the_paper_arm_steps_as_its_own_plant():
    from afsmc.sim.plant import MujocoPlant

    ours = MjcfPlant(arm_source("two_link_elbow"), timestep=0.0005)
    paper = MujocoPlant(TABLE1_TRUE, timestep=0.0005)
    q0, qd0 = np.array([0.4, 1.1]), np.array([0.2, -0.3])
    ours.reset(q0, qd0)
    paper.reset(q0, qd0)
    rng = np.random.default_rng(4)
    for _ in range(400):
        tau = rng.uniform(-50, 50, 2)
        ours.step(tau, np.zeros(2))
        paper.step(tau, np.zeros(2))
    np.testing.assert_allclose(ours.observe()[0], paper.observe().q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(ours.observe()[2], paper.observe().x, rtol=0, atol=1e-13)


def test_a_grasp_that_updates_the_nominal_model_puts_the_payload_in_it_too():
    from afsmc.arm.estimate import PAYLOAD_BODY

    source = arm_source("puma560")
    plant = MjcfPlant(source, timestep=0.0005)
    nominal = _nominal("puma560")
    q0 = np.asarray(PUMA_Q0)
    plant.reset(q0, np.zeros(6))
    x0 = plant.observe()[2]
    Law = REGISTRY["afsmc80"]
    law = Law.from_spec(Law.Spec(type="afsmc80"), nominal=nominal, dt=0.0005, posture=q0)
    payload = Payload3(2.0, (0.0, 0.0, 0.05))
    r = python_loop(plant=plant, controller=law, trajectory=HoldPoint(tuple(x0)),
                    duration=0.1, dt=0.0005, q0=q0, qd0=np.zeros(6),
                    events=(PayloadEvent(0.05, payload, update_nominal=True),))
    assert r.ok
    assert nominal.model.body(PAYLOAD_BODY).mass[0] == 2.0 == plant.model.body(PAYLOAD_BODY).mass[0]
