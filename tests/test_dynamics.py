"""Physics identities of the analytic model (no copied outputs)."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm import closed_forms
from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.params import TABLE1_TRUE


def numeric_derivative(f, x, h=1e-6):
    cols = []
    for i in range(len(x)):
        dx = np.zeros_like(x)
        dx[i] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.stack(cols, axis=-1)


def test_mass_matrix_is_symmetric_positive_definite(arm, payload, states):
    for q, _ in states:
        M = dyn.mass_matrix(q, arm, payload)
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12)
        assert np.all(np.linalg.eigvalsh(M) > 0)


def test_mass_matrix_matches_the_closed_form_of_the_notes(states):
    p = TABLE1_TRUE
    for q, _ in states:
        c2 = np.cos(q[1])
        a = p.L2**2 * p.m2 + p.L1 * p.L2 * p.m2 * c2
        expected = np.array(
            [
                [p.L2**2 * p.m2 + 2 * p.L1 * p.L2 * p.m2 * c2 + p.L1**2 * (p.m1 + p.m2), a],
                [a, p.L2**2 * p.m2],
            ]
        )
        np.testing.assert_allclose(dyn.mass_matrix(q, p), expected, rtol=1e-14)


def test_mdot_minus_2v_is_skew_symmetric(arm, payload, states):
    for q, qd in states:
        Mdot = numeric_derivative(lambda x: dyn.mass_matrix(x, arm, payload), q) @ qd
        N = Mdot - 2 * dyn.coriolis_matrix(q, qd, arm, payload)
        np.testing.assert_allclose(N + N.T, 0, atol=1e-6 * max(1.0, np.abs(Mdot).max()))


def test_coriolis_matrix_times_qd_gives_the_velocity_terms(arm, payload, states):
    for q, qd in states:
        np.testing.assert_allclose(
            dyn.coriolis_matrix(q, qd, arm, payload) @ qd,
            dyn.velocity_terms(q, qd, arm, payload),
            rtol=1e-12,
            atol=1e-12,
        )


def test_gravity_is_the_gradient_of_potential_energy(arm, payload, states):
    for q, _ in states[:30]:
        grad = numeric_derivative(lambda x: np.array([dyn.potential_energy(x, arm, payload)]), q)
        np.testing.assert_allclose(grad[0], dyn.gravity(q, arm, payload), rtol=1e-6, atol=1e-6)


def test_jacobian_matches_finite_differences_of_the_tip_position(arm, payload, states):
    for q, _ in states:
        Jfd = numeric_derivative(lambda x: kin.tip_position(x, arm, payload), q)
        np.testing.assert_allclose(kin.jacobian(q, arm, payload), Jfd, rtol=1e-7, atol=1e-8)


def test_jacobian_dot_qd_matches_finite_differences_along_the_motion(arm, payload, states):
    for q, qd in states:
        h = 1e-6
        Jdot = (kin.jacobian(q + h * qd, arm, payload) - kin.jacobian(q - h * qd, arm, payload)) / (
            2 * h
        )
        np.testing.assert_allclose(
            kin.jacobian_dot_qd(q, qd, arm, payload), Jdot @ qd, rtol=1e-6, atol=1e-6
        )


def test_lagrange_equations_hold_for_the_point_mass_energy(arm, payload, states):
    """M qdd + h = tau is d/dt dT/dqd - dT/dq + dU/dq = tau with T, U from the point masses."""
    for q, qd in states[:30]:

        def dT_dqd(q_, qd_):
            return dyn.mass_matrix(q_, arm, payload) @ qd_

        dT_dq = numeric_derivative(
            lambda x, qd=qd: np.array([dyn.kinetic_energy(x, qd, arm, payload)]), q
        )[0]
        # d/dt (M qd) at qdd = 0 is Mdot qd
        ddt = numeric_derivative(lambda x, qd=qd: dT_dqd(x, qd), q) @ qd
        np.testing.assert_allclose(
            ddt - dT_dq, dyn.velocity_terms(q, qd, arm, payload), rtol=1e-6, atol=1e-6
        )


def test_the_float_task_space_model_equals_its_composition_from_the_parts(arm, payload, states):
    for load in (None, payload):
        for q, qd in states:
            fast = dyn.task_space_model(q, qd, arm, load)
            ref = dyn.task_space_model_reference(q, qd, arm, load)
            for a, b in zip(fast, ref, strict=True):
                np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())


def test_task_space_mass_matrix_is_positive_definite(arm, states):
    for q, qd in states:
        _, M_x, _ = dyn.task_space_model_reference(q, qd, arm)  # the generic J^-T M J^-1
        np.testing.assert_allclose(M_x, M_x.T, atol=1e-9 * np.abs(M_x).max())
        assert np.all(np.linalg.eigvalsh(0.5 * (M_x + M_x.T)) > 0)


def test_task_space_dynamics_reproduce_joint_space_accelerations(arm, payload, states):
    """M_x Xdd + H_x = F with F = J^-T tau gives the same motion as M qdd + h = tau."""
    rng = np.random.default_rng(3)
    for q, qd in states[:40]:
        tau = rng.normal(0, 20, 2)
        qdd = np.linalg.solve(dyn.mass_matrix(q, arm, payload), tau - dyn.bias(q, qd, arm, payload))
        J, M_x, H_x = dyn.task_space_model(q, qd, arm, payload)
        Xdd = J @ qdd + kin.jacobian_dot_qd(q, qd, arm, payload)
        np.testing.assert_allclose(M_x @ Xdd + H_x, np.linalg.solve(J.T, tau), rtol=1e-8, atol=1e-8)


def test_generic_transform_with_the_tip_frame_jacobian_equals_the_corrected_closed_forms(
    arm, states
):
    for q, qd in states:
        J3 = closed_forms.paper_jacobian_tip_frame(q, arm)
        h = 1e-6
        J3dot_qd = (
            (
                closed_forms.paper_jacobian_tip_frame(q + h * qd, arm)
                - closed_forms.paper_jacobian_tip_frame(q - h * qd, arm)
            )
            / (2 * h)
            @ qd
        )
        M = dyn.mass_matrix(q, arm)
        M_x, H_x = dyn.task_space(J3, M, dyn.bias(q, qd, arm), J3dot_qd)
        _, G_x = dyn.task_space(J3, M, dyn.gravity(q, arm), np.zeros(2))
        scale = np.abs(M_x).max()
        np.testing.assert_allclose(M_x, closed_forms.paper_mass_matrix_x(q, arm), atol=1e-9 * scale)
        np.testing.assert_allclose(G_x, closed_forms.paper_gravity_x(q, arm), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(
            H_x,
            closed_forms.paper_velocity_terms_x(q, qd, arm) + closed_forms.paper_gravity_x(q, arm),
            rtol=1e-6,
            atol=1e-6 * np.abs(H_x).max(),
        )


def test_tip_frame_jacobian_is_the_base_jacobian_rotated_into_link_2(states):
    for q, _ in states:
        a = q[0] + q[1]
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        np.testing.assert_allclose(
            closed_forms.paper_jacobian_tip_frame(q, TABLE1_TRUE),
            R.T @ kin.jacobian(q, TABLE1_TRUE),
            atol=1e-12,
        )


@pytest.mark.parametrize("q2", [0.0, np.pi, 1e-5, -np.pi + 1e-6])
def test_a_state_at_the_elbow_singularity_raises(q2):
    q, qd = np.array([0.4, q2]), np.array([0.1, 0.2])
    with pytest.raises(kin.SingularConfiguration):
        dyn.task_space_model(q, qd, TABLE1_TRUE)
    with pytest.raises(kin.SingularConfiguration):
        closed_forms.paper_mass_matrix_x(q, TABLE1_TRUE)


def test_inverse_kinematics_inverts_the_forward_kinematics(arm, payload, states):
    for q, _ in states:
        x = kin.tip_position(q, arm, payload)
        elbow = 1 if kin.manipulability_sin(q, arm, payload) > 0 else -1
        q_back = kin.inverse_kinematics(x, arm, payload, elbow=elbow)
        np.testing.assert_allclose(kin.tip_position(q_back, arm, payload), x, atol=1e-10)


def test_inverse_kinematics_rejects_points_out_of_reach():
    with pytest.raises(kin.Unreachable):
        kin.inverse_kinematics(np.array([2.0, 0.0]), TABLE1_TRUE)
    with pytest.raises(kin.Unreachable):
        kin.inverse_kinematics(np.array([0.1, 0.0]), TABLE1_TRUE)


# ------------------------------------------------------------ the point masses, written again
def point_masses(q, arm, payload):
    """(mass, base-frame position) of every point mass, from the geometry alone: m1 at the
    elbow, m2 at the link-2 tip, a payload at the tip plus its offset in the link-2 frame."""
    a = q[0] + q[1]
    elbow = arm.L1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = elbow + arm.L2 * np.array([np.cos(a), np.sin(a)])
    masses = [(arm.m1, elbow), (arm.m2, tip)]
    if payload is not None:
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        masses.append((payload.mass, tip + R @ np.asarray(payload.offset)))
    return masses


def tool_point(q, arm, payload):
    return point_masses(q, arm, payload)[-1][1]


def test_kinetic_energy_and_the_mass_matrix_are_half_sum_m_v_squared(arm, payload, states):
    h = 1e-6
    for q, qd in states[:40]:
        before, after = point_masses(q - h * qd, arm, payload), point_masses(q + h * qd, arm,
                                                                             payload)
        T = sum(0.5 * m * np.sum(((p1 - p0) / (2 * h)) ** 2)
                for (m, p0), (_, p1) in zip(before, after, strict=True))
        assert dyn.kinetic_energy(q, qd, arm, payload) == pytest.approx(T, rel=1e-7, abs=1e-9)
        assert 0.5 * qd @ dyn.mass_matrix(q, arm, payload) @ qd == pytest.approx(T, rel=1e-7,
                                                                                 abs=1e-9)


def test_potential_energy_is_sum_m_g_y_and_gravity_is_its_gradient(arm, payload, states):
    def U(q):
        return sum(m * arm.g * p[1] for m, p in point_masses(q, arm, payload))

    for q, _ in states[:40]:
        assert dyn.potential_energy(q, arm, payload) == pytest.approx(U(q), rel=1e-12, abs=1e-12)
        grad = numeric_derivative(lambda x: np.array([U(x)]), q)[0]
        np.testing.assert_allclose(dyn.gravity(q, arm, payload), grad, rtol=1e-6, atol=1e-6)


def test_the_bias_is_the_velocity_terms_plus_gravity(arm, payload, states):
    for q, qd in states[:20]:
        np.testing.assert_allclose(
            dyn.bias(q, qd, arm, payload),
            dyn.velocity_terms(q, qd, arm, payload) + dyn.gravity(q, arm, payload), rtol=1e-14)


def test_the_measured_point_is_the_tool_point_of_the_payload_or_the_tip(arm, payload, states):
    for q, _ in states[:40]:
        x = kin.tip_position(q, arm, payload)
        np.testing.assert_allclose(x, tool_point(q, arm, payload), atol=1e-12)
        r, phi = kin.measured_point(arm, payload)
        elbow = point_masses(q, arm, None)[0][1]
        assert np.linalg.norm(x - elbow) == pytest.approx(r, rel=1e-12)
        assert kin.manipulability_sin(q, arm, payload) == pytest.approx(
            np.linalg.det(kin.jacobian(q, arm, payload)) / (arm.L1 * r), rel=1e-9, abs=1e-12)
        d2 = float(x @ x)
        assert kin.elbow_cosine(d2, arm.L1, r) == pytest.approx(np.cos(q[1] + phi), abs=1e-9)


def test_a_massless_payload_moves_the_measured_point_but_not_the_dynamics(states):
    from afsmc.arm.params import Payload

    tool = Payload(0.0, (0.2, 0.1))
    assert len(dyn.distal_masses(TABLE1_TRUE, tool)) == 1
    assert len(dyn.distal_masses(TABLE1_TRUE, Payload(0.5, (0.2, 0.1)))) == 2
    for q, qd in states[:10]:
        np.testing.assert_allclose(dyn.mass_matrix(q, TABLE1_TRUE, tool),
                                   dyn.mass_matrix(q, TABLE1_TRUE), rtol=1e-14)
        np.testing.assert_allclose(dyn.bias(q, qd, TABLE1_TRUE, tool),
                                   dyn.bias(q, qd, TABLE1_TRUE), rtol=1e-14)
        assert np.abs(kin.tip_position(q, TABLE1_TRUE, tool)
                      - kin.tip_position(q, TABLE1_TRUE)).max() > 0.05


@pytest.mark.parametrize("elbow", [1, -1])
def test_inverse_kinematics_picks_the_elbow_it_is_asked_for(elbow, arm, payload, states):
    for q, _ in states[:30]:
        x = kin.tip_position(q, arm, payload)
        q_back = kin.inverse_kinematics(x, arm, payload, elbow=elbow)
        np.testing.assert_allclose(kin.tip_position(q_back, arm, payload), x, atol=1e-10)
        assert np.sign(kin.manipulability_sin(q_back, arm, payload)) == elbow


def test_an_unreachable_point_is_reported_with_the_workspace_annulus():
    with pytest.raises(kin.Unreachable, match=r"^point \(2\.000, 0\.000\) m is outside the "
                       r"workspace 0\.200 m <= \|X\| <= 1\.800 m$"):
        kin.inverse_kinematics(np.array([2.0, 0.0]), TABLE1_TRUE)


@pytest.mark.parametrize("model", [dyn.task_space_model, dyn.task_space_model_reference])
def test_the_singularity_threshold_sits_at_sin_q2_of_about_a_thousandth(model):
    """det J / (|J_1| |J_2|) = L1 sin q2 / |X| for the bare arm: refused below 1e-3.

    |X| is 1.8 m stretched (q2 near 0) and 0.2 m folded (q2 near pi)."""
    qd = np.array([0.1, 0.2])
    for q1 in (0.4, 1.4, -2.0):  # both columns of J enter the scale, whatever their direction
        for q2 in (3e-3, -3e-3, np.pi - 3e-4):  # 1.7e-3, 1.5e-3: near, not at, no exception
            model(np.array([q1, q2]), qd, TABLE1_TRUE)
        for q2 in (1e-3, -1e-3, np.pi - 1.5e-4):  # 5.6e-4, 7.5e-4
            with pytest.raises(kin.SingularConfiguration,
                               match=r"^Jacobian is singular \(\|det J\|"):
                model(np.array([q1, q2]), qd, TABLE1_TRUE)


def test_inverse_kinematics_defaults_to_the_positive_elbow_and_reaches_the_boundary():
    x = kin.tip_position(np.array([0.3, 1.2]), TABLE1_TRUE)
    np.testing.assert_allclose(kin.inverse_kinematics(x, TABLE1_TRUE), [0.3, 1.2], atol=1e-12)
    arm = TABLE1_TRUE.replace(L1=1.0, L2=0.5)  # reach 1.5 m and 0.5 m: exact squares
    np.testing.assert_allclose(kin.inverse_kinematics(np.array([1.5, 0.0]), arm), [0.0, 0.0],
                               atol=1e-12)
    np.testing.assert_allclose(kin.inverse_kinematics(np.array([0.5, 0.0]), arm), [0.0, np.pi],
                               atol=1e-12)


def test_the_drawn_elbow_and_tip_are_the_kinematics_of_link_one_and_of_the_bare_tip(arm, states):
    q = np.array([s[0] for s in states])
    elbow, tip = kin.link_points(q, arm)
    for k, qk in enumerate(q):
        np.testing.assert_allclose(tip[k], kin.tip_position(qk, arm), atol=1e-14)
        np.testing.assert_allclose(elbow[k], arm.L1 * np.array([np.cos(qk[0]), np.sin(qk[0])]),
                                   atol=1e-14)
    assert elbow.shape == tip.shape == (len(q), 2)
