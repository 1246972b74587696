"""Every term of every control law, against the paper's equation written again here.

Each law is built with random, unequal gains (a non-symmetric beta, different values per axis)
and stepped on random measurements; its force F, its logged terms and its adaptive state after
one step are compared with the equation evaluated independently in this file (numpy's inverse
for the task-space model, Gaussians and Z-functions written out, finite differences for the
premise gradients). Dropping any term, or flipping its sign, changes F or the state by far more
than the tolerance, so the suite fails (docs/mutation.md: the mutation score that checks this).
"""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.params import TABLE1_NOMINAL, TABLE1_TRUE, Payload
from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80, linear_prior
from afsmc.control.base import as_gain_matrix, as_pair
from afsmc.control.classic import ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.fuzzy import RuleBase
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

LAM = np.array([31.0, 57.0])
DT = 1e-3
COMMON = {"nominal": TABLE1_NOMINAL, "lam": LAM, "dt": DT}
BETA = np.array([[80.0, 13.0], [-7.0, 60.0]])  # positive definite, not symmetric
K = np.array([170.0, 150.0])
RULES = RuleBase.of([-0.2, -0.08, 0.0, 0.1, 0.2], [0.1, 0.07, 0.09, 0.11, 0.1])


def measurement(rng: np.random.Generator, s_scale: float = 0.05) -> dict[str, np.ndarray]:
    """A random measured state and reference with |s| of the order of ``s_scale`` m/s."""
    q = np.array([0.3, 1.4]) + rng.normal(0, 0.2, 2)
    qd = rng.normal(0, 0.8, 2)
    x = kin.tip_position(q, TABLE1_TRUE)
    xd = kin.jacobian(q, TABLE1_TRUE) @ qd
    return {
        "q": q,
        "qd": qd,
        "x": x,
        "xd": xd,
        "x_des": x + rng.normal(0, s_scale / 60, 2),
        "xd_des": xd + rng.normal(0, s_scale, 2),
        "xdd_des": rng.normal(0, 0.5, 2),
    }


def paper_terms(kw, params=TABLE1_NOMINAL, payload=None):
    """Eq. (11)-(12), (14)-(17), (20) evaluated independently: (e, edot, s, M_x, H_x, F_hat)."""
    q, qd = kw["q"], kw["qd"]
    J = kin.jacobian(q, params, payload)
    J_inv = np.linalg.inv(J)
    M_x = J_inv.T @ dyn.mass_matrix(q, params, payload) @ J_inv
    H_x = J_inv.T @ dyn.bias(q, qd, params, payload) - M_x @ kin.jacobian_dot_qd(
        q, qd, params, payload
    )
    e = kw["x"] - kw["x_des"]
    edot = kw["xd"] - kw["xd_des"]
    s = edot + LAM * e
    F_hat = M_x @ (kw["xdd_des"] - LAM * edot) + H_x
    return e, edot, s, M_x, H_x, F_hat


def normalized_gaussians(s, centres, widths):
    """Eq. (57), (60) written out: mu_j = exp(-((s - c_j)/zeta_j)^2), Psi_j = mu_j / sum mu."""
    mu = np.exp(-(((s[:, None] - centres) / widths) ** 2))
    return mu / mu.sum(axis=1, keepdims=True)


def z_function(s, a):
    """Eq. (49) written out: 1 below -a, 0 above a, two parabolas in between."""
    out = np.empty_like(s)
    for i, v in enumerate(s):
        if v <= -a:
            out[i] = 1.0
        elif v <= 0:
            out[i] = 1.0 - 2.0 * ((v + a) / (2 * a)) ** 2
        elif v <= a:
            out[i] = 2.0 * ((v - a) / (2 * a)) ** 2
        else:
            out[i] = 0.0
    return out


def close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)


def seeds(n=20):
    return [np.random.default_rng(i) for i in range(n)]


# ------------------------------------------------------------------ the shared step (base.py)
def test_the_sliding_surface_and_the_torque_are_eq_14_to_20_and_eq_9():
    ctrl = SMC36(K=K, beta=BETA, **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        e, edot, s, M_x, H_x, F_hat = paper_terms(kw)
        model = ctrl.model(kw["q"], kw["qd"])
        sl = ctrl.sliding(model, kw["x"], kw["xd"], kw["x_des"], kw["xd_des"], kw["xdd_des"])
        close(sl.e, e)
        close(sl.edot, edot)
        close(sl.s, s)
        close(sl.xdd_d, kw["xdd_des"])
        close(sl.xdd_r, kw["xdd_des"] - LAM * edot)
        close(sl.F_hat, F_hat)
        close(model.M_x, M_x)
        close(model.H_x, H_x)
        out = ctrl.step(**kw)
        close(out.s, s)
        close(out.tau, kin.jacobian(kw["q"], TABLE1_NOMINAL).T @ out.F)


def test_a_nominal_payload_moves_the_controllers_model_to_the_tool_point():
    ctrl = SMC36(K=K, beta=BETA, **COMMON)
    kw = measurement(np.random.default_rng(1))
    load = Payload(1.5, (0.1, -0.05))
    ctrl.set_nominal_payload(load)
    assert ctrl.nominal_payload is load
    *_, F_hat = paper_terms(kw, payload=load)
    out = ctrl.step(**kw)
    close(out.F, F_hat - K * np.sign(out.s) - BETA @ out.s)
    close(out.tau, kin.jacobian(kw["q"], TABLE1_NOMINAL, load).T @ out.F)
    ctrl.set_nominal_payload(None)
    *_, F_bare = paper_terms(kw)
    close(ctrl.step(**kw).F, F_bare - K * np.sign(out.s) - BETA @ out.s)


def test_gains_are_validated_with_a_message_naming_them():
    np.testing.assert_array_equal(as_pair(3.0, "K"), [3.0, 3.0])
    np.testing.assert_array_equal(as_pair([1.0, 2.0], "K"), [1.0, 2.0])
    np.testing.assert_array_equal(as_pair(0.0, "delta", positive=False), [0.0, 0.0])
    with pytest.raises(ValueError, match=r"^K: must be finite$"):
        as_pair([1.0, np.inf], "K")
    with pytest.raises(ValueError, match=r"^K: must be > 0$"):
        as_pair([1.0, 0.0], "K")
    with pytest.raises(ValueError, match=r"^delta: must be >= 0$"):
        as_pair([1.0, -1e-9], "delta", positive=False)
    np.testing.assert_array_equal(as_gain_matrix(4.0, "beta"), np.diag([4.0, 4.0]))
    np.testing.assert_array_equal(as_gain_matrix([4.0, 5.0], "beta"), np.diag([4.0, 5.0]))
    np.testing.assert_array_equal(as_gain_matrix(BETA, "beta"), BETA)
    for bad in ([[1.0, 0.0, 0.0]] * 2, [[1.0, np.nan], [0.0, 1.0]]):
        with pytest.raises(ValueError, match=r"^beta: must be a number, 2 numbers or a 2x2"):
            as_gain_matrix(bad, "beta")
    for bad in ([[1.0, 3.0], [3.0, 1.0]], [[0.0, 0.0], [0.0, 1.0]]):  # indefinite, semidefinite
        with pytest.raises(ValueError, match=r"^beta: must be positive definite$"):
            as_gain_matrix(bad, "beta")
    with pytest.raises(ValueError, match=r"^dt: must be > 0$"):
        SMC36(K=K, beta=BETA, nominal=TABLE1_NOMINAL, lam=LAM, dt=0.0)
    with pytest.raises(ValueError, match=r"^lambda: must be > 0$"):
        SMC36(K=K, beta=BETA, nominal=TABLE1_NOMINAL, lam=[1.0, 0.0], dt=DT)


def test_a_gain_array_is_copied_so_the_caller_cannot_change_the_law():
    beta = BETA.copy()
    k = K.copy()
    ctrl = SMC36(K=k, beta=beta, **COMMON)
    beta[:] = 0.0
    k[:] = 0.0
    np.testing.assert_array_equal(ctrl.beta, BETA)
    np.testing.assert_array_equal(ctrl.K, K)


# ------------------------------------------------------------------ sliding mode (smc.py)
def test_smc19_is_f_hat_minus_k_sgn_s():
    ctrl = SMC19(K=K, **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        out = ctrl.step(**kw)
        close(out.terms["switching"], K * np.sign(s))
        close(out.F, F_hat - K * np.sign(s))


def test_smc36_is_f_hat_minus_k_sgn_s_minus_beta_s():
    ctrl = SMC36(K=K, beta=BETA, **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        out = ctrl.step(**kw)
        close(out.terms["switching"], K * np.sign(s))
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - K * np.sign(s) - BETA @ s)


def test_the_boundary_layer_law_saturates_s_over_phi_on_both_sides():
    phi = np.array([0.02, 0.05])
    ctrl = SMCBoundary(K=K, beta=BETA, phi=phi, **COMMON)
    seen_inside = seen_above = seen_below = False
    for rng in seeds(40):
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        r = s / phi
        sat = np.where(r > 1, 1.0, np.where(r < -1, -1.0, r))
        seen_inside |= bool(np.any(np.abs(r) < 1))
        seen_above |= bool(np.any(r > 1))
        seen_below |= bool(np.any(r < -1))
        out = ctrl.step(**kw)
        close(out.terms["switching"], K * sat)
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - K * sat - BETA @ s)
    assert seen_inside and seen_above and seen_below


# ------------------------------------------------------------------ fuzzy SMC (fsmc.py)
@pytest.mark.parametrize("half_width", [0.5, 0.03])
def test_fsmc_is_the_weighted_mean_of_eq_53_of_the_two_rule_outputs_of_eq_47(half_width):
    ctrl = FSMC(K=K, beta=BETA, half_width=half_width, **COMMON)
    assert ctrl.fuzzy_rules == 2
    for rng in seeds(30):
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        F_p = F_hat + K - BETA @ s
        F_n = F_hat - K - BETA @ s
        w = z_function(s, half_width)
        out = ctrl.step(**kw)
        close(out.terms["F_p"], F_p)
        close(out.terms["F_n"], F_n)
        close(out.terms["w_p"], w)
        close(out.F, w * F_p + (1 - w) * F_n)


def test_fsmc_refuses_a_width_that_is_not_positive():
    with pytest.raises(ValueError, match=r"^half_width: must be > 0$"):
        FSMC(K=K, beta=BETA, half_width=0.0, **COMMON)


# ------------------------------------------------------------------ adaptive fuzzy (61), (80)
def random_eta(rng):
    return rng.normal(0, 100, RULES.centres.shape)


def test_afsmc61_is_f_hat_minus_eta_psi_minus_beta_s_and_adapts_by_eq_77():
    rng = np.random.default_rng(11)
    delta = np.array([1500.0, 2500.0])
    ctrl = AFSMC61(beta=BETA, rules=RULES, delta=delta, eta0=random_eta(rng), **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        eta = ctrl.eta.copy()
        psi = normalized_gaussians(s, RULES.centres, RULES.widths)
        rho = (eta * psi).sum(axis=1)
        out = ctrl.step(**kw)
        close(out.terms["rho"], rho)
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - rho - BETA @ s)
        close(ctrl.eta, eta + DT * delta[:, None] * s[:, None] * psi)


@pytest.mark.parametrize("mode", ["sign", "tanh"])
def test_afsmc80_adds_the_robust_gamma_term_of_eq_80(mode):
    rng = np.random.default_rng(12)
    Gamma, width = np.array([7.0, 3.0]), 0.02
    delta = np.array([1500.0, 2500.0])
    ctrl = AFSMC80(beta=BETA, rules=RULES, delta=delta, eta0=random_eta(rng), Gamma=Gamma,
                   gamma_mode=mode, gamma_width=width, **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        eta = ctrl.eta.copy()
        psi = normalized_gaussians(s, RULES.centres, RULES.widths)
        rho = (eta * psi).sum(axis=1)
        robust = Gamma * (np.sign(s) if mode == "sign" else np.tanh(s / width))
        out = ctrl.step(**kw)
        close(out.terms["robust"], robust)
        close(out.terms["rho"], rho)
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - robust - rho - BETA @ s)
        close(ctrl.eta, eta + DT * delta[:, None] * s[:, None] * psi)


def test_afsmc_settings_are_validated():
    eta0 = np.zeros(RULES.centres.shape)
    common = {"beta": BETA, "rules": RULES, "delta": 1.0, **COMMON}
    with pytest.raises(ValueError, match=r"^eta0: must be finite, shape \(2, 5\)$"):
        AFSMC61(eta0=np.zeros((2, 4)), **common)
    with pytest.raises(ValueError, match=r"^eta0: must be finite"):
        AFSMC61(eta0=np.full((2, 5), np.nan), **common)
    with pytest.raises(ValueError, match=r"^gamma_mode: must be 'sign' or 'tanh'$"):
        AFSMC80(eta0=eta0, Gamma=1.0, gamma_mode="sat", **common)
    with pytest.raises(ValueError, match=r"^gamma_width: must be > 0$"):
        AFSMC80(eta0=eta0, Gamma=1.0, gamma_width=0.0, **common)
    ctrl = AFSMC80(eta0=eta0, Gamma=1.0, **common)
    assert ctrl.gamma_mode == "sign" and ctrl.gamma_width == 0.01
    assert ctrl.fuzzy_rules == 5 and ctrl.adaptive_parameters == 10


def test_the_adaptive_state_is_labelled_axis_by_axis_and_term_by_term():
    ctrl = AFSMC61(beta=BETA, rules=RULES, delta=1.0, eta0=np.zeros((2, 5)), **COMMON)
    assert ctrl.state_labels == tuple(
        f"eta_{a}_{t}" for a in "xy" for t in ("NB", "NS", "ZE", "PS", "PB"))
    # the labels name the state: eta[0, 1] is axis x, term NS
    ctrl.state[1] = 42.0
    assert ctrl.eta[0, 1] == 42.0


def test_the_linear_prior_scales_each_axis_gain_by_centre_over_the_largest_centre():
    rules = RuleBase.of([[-0.3, 0.0, 0.1], [-0.1, 0.05, 0.4]], [0.1, 0.1, 0.1])
    eta0 = linear_prior(rules, [170.0, 150.0])
    np.testing.assert_allclose(eta0, [[-170.0, 0.0, 170.0 / 3], [-150.0 / 4, 150.0 / 8, 150.0]])


# ------------------------------------------------------------------ Shahnazi (reconstruction)
SH_RATES = {"delta": [1500.0, 2500.0], "delta_c": [0.3, 0.2], "delta_w": [0.25, 0.4],
            "gamma_p": [90.0, 110.0], "gamma_i": [80.0, 120.0]}


def shahnazi(rng, zeta_min=0.02):
    return Shahnazi(beta=BETA, rules=RULES, eta0=random_eta(rng), kP0=[3.0, 4.0],
                    kI0=[5.0, 6.0], zeta_min=zeta_min, **SH_RATES, **COMMON)


def shahnazi_rho(s, eta, c, zeta):
    return (eta * normalized_gaussians(s, c, zeta)).sum(axis=1)


def split(state, m):
    n = 2 * m
    return (state[:n].reshape(2, m), state[n:2 * n].reshape(2, m),
            state[2 * n:3 * n].reshape(2, m), state[3 * n:3 * n + 2],
            state[3 * n + 2:3 * n + 4], state[3 * n + 4:])


def random_shahnazi_state(rng, m):
    eta = rng.normal(0, 100, (2, m))
    c = RULES.centres + rng.normal(0, 0.01, (2, m))
    zeta = rng.uniform(0.05, 0.15, (2, m))
    return np.concatenate([eta.ravel(), c.ravel(), zeta.ravel(), rng.uniform(1, 5, 2),
                           rng.uniform(1, 5, 2), rng.normal(0, 0.01, 2)])


def test_shahnazi_force_is_f_hat_minus_beta_s_minus_rho_minus_pi():
    rng = np.random.default_rng(13)
    ctrl = shahnazi(rng)
    for rng in seeds():
        ctrl.state = random_shahnazi_state(rng, 5)
        eta, c, zeta, kP, kI, z = split(ctrl.state, 5)
        kw = measurement(rng, s_scale=rng.choice([0.05, 0.3]))  # 0.3: memberships sum below 1
        *_, s, _, _, F_hat = paper_terms(kw)
        rho = shahnazi_rho(s, eta, c, zeta)
        pi = kP * s + kI * z
        out = ctrl.step(**kw)
        close(out.terms["rho"], rho)
        close(out.terms["pi"], pi)
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - BETA @ s - rho - pi)


def test_shahnazi_adapts_every_parameter_along_s_times_the_gradient_of_its_output():
    """d theta/dt = rate * s * d(rho + pi)/d theta for theta in (eta, c, zeta, kP, kI), with the
    premise gradients taken by finite differences of rho; dz/dt = s."""
    ctrl = shahnazi(np.random.default_rng(14))
    rates = {k: np.asarray(v)[:, None] for k, v in SH_RATES.items()}
    for rng in seeds(10):
        before = random_shahnazi_state(rng, 5)
        ctrl.state = before.copy()
        eta, c, zeta, kP, kI, z = split(before, 5)
        kw = measurement(rng)
        s = paper_terms(kw)[2]
        h = 1e-7
        d_c, d_zeta = np.zeros_like(c), np.zeros_like(zeta)
        for j in range(5):
            dc = np.zeros_like(c)
            dc[:, j] = h
            d_c[:, j] = (shahnazi_rho(s, eta, c + dc, zeta)
                         - shahnazi_rho(s, eta, c - dc, zeta)) / (2 * h)
            d_zeta[:, j] = (shahnazi_rho(s, eta, c, zeta + dc)
                            - shahnazi_rho(s, eta, c, zeta - dc)) / (2 * h)
        psi = normalized_gaussians(s, c, zeta)
        ctrl.step(**kw)
        eta1, c1, zeta1, kP1, kI1, z1 = split(ctrl.state, 5)
        sc = s[:, None]
        np.testing.assert_allclose(eta1, eta + DT * rates["delta"] * sc * psi, rtol=1e-12)
        np.testing.assert_allclose((c1 - c) / DT, rates["delta_c"] * sc * d_c,
                                   rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose((zeta1 - zeta) / DT, rates["delta_w"] * sc * d_zeta,
                                   rtol=1e-5, atol=1e-7)
        assert np.abs(c1 - c).max() > 1e-9 and np.abs(zeta1 - zeta).max() > 1e-9
        close(kP1, kP + DT * np.asarray(SH_RATES["gamma_p"]) * s * s)
        close(kI1, kI + DT * np.asarray(SH_RATES["gamma_i"]) * s * z)
        close(z1, z + DT * s)


def test_shahnazi_projects_widths_onto_zeta_min_and_pi_gains_onto_zero_but_not_z():
    zeta_min = 0.06
    ctrl = Shahnazi(beta=BETA, rules=RULES, eta0=np.zeros((2, 5)), kP0=0.0, kI0=0.0,
                    zeta_min=zeta_min, delta=0.0, delta_c=0.0, delta_w=50.0, gamma_p=0.0,
                    gamma_i=1e4, **COMMON)
    clamped = free = 0
    for rng in seeds(20):
        state = random_shahnazi_state(rng, 5)
        n = 10
        state[2 * n:3 * n] = zeta_min + rng.uniform(0, 1e-3, n)  # just above the bound
        state[3 * n] = -1.0  # a negative kP_x is projected back to zero
        state[3 * n + 2:3 * n + 4] = 1e-6  # kI about to be pushed below zero when s z < 0
        state[3 * n + 4:] = rng.normal(0, 0.05, 2)
        ctrl.state = state.copy()
        kw = measurement(rng)
        s = paper_terms(kw)[2]
        # the unprojected step, from the same law with a bound that never binds
        free_ctrl = Shahnazi(beta=BETA, rules=RULES, eta0=np.zeros((2, 5)), kP0=0.0, kI0=0.0,
                             zeta_min=1e-12, delta=0.0, delta_c=0.0, delta_w=50.0, gamma_p=0.0,
                             gamma_i=1e4, **COMMON)
        free_ctrl.state = state.copy()
        free_ctrl.step(**kw)
        ctrl.step(**kw)
        raw = free_ctrl.state
        np.testing.assert_array_equal(ctrl.state[2 * n:3 * n], np.maximum(raw[2 * n:3 * n],
                                                                          zeta_min))
        np.testing.assert_array_equal(ctrl.state[3 * n:3 * n + 4], np.maximum(
            raw[3 * n:3 * n + 4], 0.0))
        np.testing.assert_array_equal(ctrl.state[:2 * n], raw[:2 * n])
        np.testing.assert_array_equal(ctrl.state[3 * n + 4:], raw[3 * n + 4:])  # z is free
        assert ctrl.state[3 * n] == 0.0
        clamped += int(np.sum(raw[2 * n:3 * n] < zeta_min)) + int(np.sum(raw[3 * n + 2:] < 0))
        free += int(np.sum(raw[2 * n:3 * n] > zeta_min))
        assert np.all(np.sign(ctrl.state[3 * n + 4:]) == np.sign(state[3 * n + 4:] + DT * s))
    assert clamped > 10 and free > 10


def test_shahnazi_state_layout_labels_and_settings():
    ctrl = shahnazi(np.random.default_rng(15))
    labels = ctrl.state_labels
    assert len(labels) == ctrl.state.size == 6 * 5 + 6
    assert labels[:2] == ("eta_x_NB", "eta_x_NS") and labels[5] == "eta_y_NB"
    assert labels[10] == "c_x_NB" and labels[20] == "zeta_x_NB"
    assert labels[30:] == ("kP_x", "kP_y", "kI_x", "kI_y", "z_x", "z_y")
    np.testing.assert_array_equal(ctrl.state[10:20], RULES.centres.ravel())
    np.testing.assert_array_equal(ctrl.state[20:30], RULES.widths.ravel())
    np.testing.assert_array_equal(ctrl.state[30:], [3.0, 4.0, 5.0, 6.0, 0.0, 0.0])
    assert ctrl.adaptive_parameters == 34 and ctrl.fuzzy_rules == 5
    with pytest.raises(ValueError, match=r"^zeta_min: must be > 0$"):
        shahnazi(np.random.default_rng(0), zeta_min=0.0)
    with pytest.raises(ValueError, match=r"^eta0: must have shape \(2, 5\)$"):
        Shahnazi(beta=BETA, rules=RULES, eta0=np.zeros((2, 3)), kP0=0.0, kI0=0.0, zeta_min=0.1,
                 **SH_RATES, **COMMON)


# ------------------------------------------------------------------ classic baselines
def test_computed_torque_is_m_x_times_the_pd_corrected_acceleration_plus_h_x():
    Kp, Kd = np.array([400.0, 900.0]), np.array([40.0, 60.0])
    ctrl = ComputedTorque(Kp=Kp, Kd=Kd, **COMMON)
    for rng in seeds():
        kw = measurement(rng)
        e, edot, _, M_x, H_x, _ = paper_terms(kw)
        pd = -Kd * edot - Kp * e
        out = ctrl.step(**kw)
        close(out.terms["pd"], pd)
        close(out.F, M_x @ (kw["xdd_des"] + pd) + H_x)


def test_super_twisting_is_continuous_in_f_and_switches_dv_dt():
    k1, k2 = np.array([30.0, 20.0]), np.array([500.0, 300.0])
    ctrl = SuperTwisting(k1=k1, k2=k2, beta=BETA, **COMMON)
    assert ctrl.state_labels == ("v_x", "v_y")
    np.testing.assert_array_equal(ctrl.state, [0.0, 0.0])
    for rng in seeds():
        ctrl.state = rng.normal(0, 10, 2)
        v = ctrl.state.copy()
        kw = measurement(rng)
        *_, s, _, _, F_hat = paper_terms(kw)
        twisting = k1 * np.sqrt(np.abs(s)) * np.sign(s)
        out = ctrl.step(**kw)
        close(out.terms["twisting"], twisting)
        close(out.terms["v"], v)
        close(out.terms["damping"], BETA @ s)
        close(out.F, F_hat - BETA @ s - twisting + v)
        close(ctrl.state, v - DT * k2 * np.sign(s))


# ------------------------------------------------------------------ settings and edge cases
POSITIVE, NON_NEGATIVE = "> 0", ">= 0"
RULE_KW = {"rules": RULES, "eta0": np.zeros((2, 5))}
LAWS = {
    SMC19: ({"K": K}, {"K": POSITIVE}),
    SMC36: ({"K": K, "beta": BETA}, {"K": POSITIVE}),
    SMCBoundary: ({"K": K, "beta": BETA, "phi": 0.02}, {"K": POSITIVE, "phi": POSITIVE}),
    FSMC: ({"K": K, "beta": BETA}, {"K": POSITIVE}),
    AFSMC61: ({"beta": BETA, "delta": 1.0, **RULE_KW}, {"delta": NON_NEGATIVE}),
    AFSMC80: ({"beta": BETA, "delta": 1.0, "Gamma": 1.0, **RULE_KW},
              {"delta": NON_NEGATIVE, "Gamma": NON_NEGATIVE}),
    Shahnazi: ({"beta": BETA, "kP0": 1.0, "kI0": 1.0, "zeta_min": 0.01, **RULE_KW,
                **{k: 1.0 for k in SH_RATES}},
               {k: NON_NEGATIVE for k in (*SH_RATES, "kP0", "kI0")}),
    ComputedTorque: ({"Kp": 1.0, "Kd": 1.0}, {"Kp": POSITIVE, "Kd": POSITIVE}),
    SuperTwisting: ({"k1": 1.0, "k2": 1.0, "beta": BETA}, {"k1": POSITIVE, "k2": POSITIVE}),
}


@pytest.mark.parametrize("cls", list(LAWS), ids=lambda c: c.name)
def test_each_gain_is_refused_by_its_own_name_when_out_of_range(cls):
    good, ranges = LAWS[cls]
    cls(**good, **COMMON)
    for gain, allowed in ranges.items():
        with pytest.raises(ValueError, match=rf"^{gain}: must be {allowed}$"):
            cls(**{**good, gain: [1.0, -1.0]}, **COMMON)
        if allowed == POSITIVE:
            with pytest.raises(ValueError, match=rf"^{gain}: must be > 0$"):
                cls(**{**good, gain: [0.0, 1.0]}, **COMMON)
        else:
            cls(**{**good, gain: 0.0}, **COMMON)  # zero is allowed
    if "beta" in good:
        with pytest.raises(ValueError, match=r"^beta: must be positive definite$"):
            cls(**{**good, "beta": -BETA}, **COMMON)


def test_a_zero_rate_or_prior_is_allowed_and_a_negative_one_is_refused():
    eta0 = linear_prior(RULES, [0.0, 150.0])
    np.testing.assert_array_equal(eta0[0], 0.0)
    with pytest.raises(ValueError, match=r"^eta0_gain: must be >= 0$"):
        linear_prior(RULES, [-1.0, 150.0])
    ctrl = Shahnazi(**{**LAWS[Shahnazi][0], "kP0": 0.0, "kI0": 0.0}, **COMMON)
    np.testing.assert_array_equal(ctrl.state[-6:-2], 0.0)


def test_gains_and_states_are_float_arrays_even_from_integers():
    assert as_pair(3, "K").dtype == float
    assert as_gain_matrix([[80, 0], [0, 80]], "beta").dtype == float
    assert as_gain_matrix(np.diag([0.5, 0.5]), "beta")[0, 0] == 0.5  # small but definite
    assert RuleBase.of([-1, 0, 1], [1, 1, 1]).centres.dtype == float
    assert RuleBase.of([-1, 0, 1], [1, 1, 1]).widths.dtype == float
    ctrl = AFSMC61(beta=BETA, rules=RULES, delta=1.0, eta0=np.ones((2, 5), dtype=int), **COMMON)
    assert ctrl.state.dtype == float
    sl = ctrl.sliding(ctrl.model(np.array([0.3, 1.4]), np.zeros(2)), [1, 0], [0, 0], [1, 0],
                      [0, 0], [0, 0])
    for field in (sl.e, sl.edot, sl.s, sl.xdd_d, sl.xdd_r):
        assert field.dtype == float


def test_a_law_without_adaptation_has_an_empty_state_and_rate():
    ctrl = SMC36(K=K, beta=BETA, **COMMON)
    assert ctrl.state.size == 0 and ctrl.adaptive_parameters == 0 and ctrl.state_labels == ()
    assert ctrl.fuzzy_rules == 0
    kw = measurement(np.random.default_rng(2))
    sl = ctrl.sliding(ctrl.model(kw["q"], kw["qd"]), kw["x"], kw["xd"], kw["x_des"],
                      kw["xd_des"], kw["xdd_des"])
    assert ctrl.rate(sl).shape == (0,)
    ctrl.step(**kw)
    assert ctrl.state.size == 0
    assert FSMC(K=K, beta=BETA, **COMMON).half_width == 0.5  # eq. (49)-(50)


def test_a_nominal_payload_given_at_construction_is_the_controllers_model():
    load = Payload(1.5, (0.1, -0.05))
    ctrl = SMC36(K=K, beta=BETA, nominal_payload=load, **COMMON)
    kw = measurement(np.random.default_rng(3))
    *_, F_hat = paper_terms(kw, payload=load)
    out = ctrl.step(**kw)
    close(out.F, F_hat - K * np.sign(out.s) - BETA @ out.s)


def test_on_the_surface_exactly_every_switching_term_is_zero():
    """At s = 0 exactly sgn(s) = 0: F = F_hat - rho(0) (adaptive) and nothing switches."""
    kw = measurement(np.random.default_rng(4))
    kw["x_des"], kw["xd_des"] = kw["x"].copy(), kw["xd"].copy()
    *_, s, _, _, F_hat = paper_terms(kw)
    assert np.all(s == 0.0)
    for ctrl in (SMC19(K=K, **COMMON), SMC36(K=K, beta=BETA, **COMMON)):
        close(ctrl.step(**kw).F, F_hat)
    af = AFSMC80(beta=BETA, delta=1.0, Gamma=[7.0, 3.0], **RULE_KW, **COMMON)
    out = af.step(**kw)
    close(out.terms["robust"], [0.0, 0.0])
    close(out.F, F_hat)  # eta0 = 0: rho = 0
    st = SuperTwisting(k1=[30.0, 20.0], k2=[500.0, 300.0], beta=BETA, **COMMON)
    st.state = np.array([4.0, -2.0])
    close(st.step(**kw).F, F_hat + np.array([4.0, -2.0]))
    close(st.state, [4.0, -2.0])


def test_the_paper_laws_default_to_the_gains_of_table_2():
    from afsmc.control.registry import REGISTRY
    from afsmc.control.spec import paper_defaults
    from afsmc.paper.results import TABLE2

    for name in ("smc19", "smc36", "fsmc", "afsmc61", "afsmc80", "shahnazi"):
        spec = paper_defaults(REGISTRY[name].Spec).model_construct()
        assert tuple(spec.lam) == TABLE2["lam"], name
        if "K" in REGISTRY[name].Spec.model_fields:
            assert tuple(spec.K) == TABLE2["K"], name
        if "beta" in REGISTRY[name].Spec.model_fields:
            assert tuple(map(tuple, spec.beta)) == TABLE2["beta"], name
    for name in ("afsmc61", "afsmc80", "shahnazi"):  # rho starts as the SMC's K sgn(s)
        spec = paper_defaults(REGISTRY[name].Spec).model_construct()
        assert tuple(spec.eta0_gain) == TABLE2["K"], name


@pytest.mark.parametrize("name", ["afsmc61", "afsmc80", "shahnazi"])
def test_a_fuzzy_law_built_from_its_spec_has_the_rule_base_and_consequents_it_declares(name):
    from afsmc.arm.params import TABLE1_NOMINAL, Payload
    from afsmc.control.fuzzy import RuleBase
    from afsmc.control.registry import REGISTRY
    from afsmc.control.spec import paper_defaults

    law = REGISTRY[name]
    spec = paper_defaults(law.Spec)(type=name, rules={"count": 5, "half_range": 0.4},
                                    eta0_gain=[30.0, 20.0])
    held = Payload(0.5, (0.05, 0.0))
    ctrl = law.from_spec(spec, nominal=TABLE1_NOMINAL, dt=1e-3, nominal_payload=held)
    assert ctrl.nominal_payload == held
    rules = RuleBase.uniform(2, ("NB", "NS", "ZE", "PS", "PB"), 0.4)
    c = rules.centres
    np.testing.assert_array_equal(c, [np.linspace(-0.4, 0.4, 5)] * 2)
    eta0 = np.array([30.0, 20.0])[:, None] * c / 0.4
    np.testing.assert_allclose(ctrl.state[:10], eta0.ravel(), rtol=0, atol=1e-15)
    assert ctrl.dt == 1e-3 and ctrl.nominal.params is TABLE1_NOMINAL
    np.testing.assert_array_equal(ctrl.lam, [35.0, 70.0])
    if name == "shahnazi":  # the premise it adapts starts at the declared rule base
        np.testing.assert_array_equal(ctrl.state[10:20], c.ravel())
        np.testing.assert_allclose(ctrl.state[20:30], np.full(10, 0.2), atol=1e-15)
        return
    np.testing.assert_array_equal(ctrl.rules.centres, c)
    np.testing.assert_allclose(ctrl.rules.widths, np.full((2, 5), 0.2), atol=1e-15)
    assert ctrl.rules.terms == ("NB", "NS", "ZE", "PS", "PB")
    # explicit centres: widths default to the smallest spacing; explicit eta0 wins over the gain
    spec = paper_defaults(law.Spec)(type=name, rules={"centres": [-0.3, 0.0, 0.1]},
                                    eta0=[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    ctrl = law.from_spec(spec, nominal=TABLE1_NOMINAL, dt=1e-3)
    np.testing.assert_array_equal(ctrl.rules.centres, [[-0.3, 0.0, 0.1]] * 2)
    np.testing.assert_allclose(ctrl.rules.widths, np.full((2, 3), 0.1), atol=1e-15)
    np.testing.assert_array_equal(ctrl.state, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    bad = spec.rules.model_copy(update={"centres": [0.0, 0.1], "widths": [0.1, -0.1]})
    with pytest.raises(ValueError, match=r"^rules: widths must be > 0"):  # named for the user
        law.from_spec(spec.model_copy(update={"rules": bad}), nominal=TABLE1_NOMINAL, dt=1e-3)


@pytest.mark.parametrize("name", ["smc19", "smc36", "fsmc", "smc_boundary", "computed_torque",
                                  "super_twisting"])
def test_a_crisp_law_built_from_its_spec_takes_each_declared_gain(name):
    from afsmc.arm.params import TABLE1_NOMINAL, Payload
    from afsmc.control.registry import REGISTRY
    from afsmc.control.spec import paper_defaults

    law = REGISTRY[name]
    Spec = paper_defaults(law.Spec)
    spec = Spec.model_construct()
    payload = Payload(1.0, (0.1, 0.0))
    ctrl = law.from_spec(Spec(type=name, **{"lambda": [3.0, 4.0]}), nominal=TABLE1_NOMINAL,
                         dt=2e-3, nominal_payload=payload)
    np.testing.assert_array_equal(ctrl.lam, [3.0, 4.0])
    assert ctrl.dt == 2e-3 and ctrl.nominal_payload == payload
    for key in law.Spec.model_fields:
        if key in ("type", "lam", "feedback", "nullspace", "regularisation"):
            continue
        np.testing.assert_array_equal(getattr(ctrl, key), getattr(spec, key), err_msg=key)
