"""Controller laws: identities with the paper's equations, adaptation, state handling."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.params import TABLE1_NOMINAL, TABLE1_TRUE
from afsmc.control import REGISTRY
from afsmc.control.fuzzy import smf, zmf
from afsmc.scenario.build import make_controller

from .helpers import ALL_CONTROLLER_SCENARIOS, shipped


def controller(name: str):
    return make_controller(shipped(ALL_CONTROLLER_SCENARIOS[name]))


def inputs(rng: np.random.Generator) -> dict[str, np.ndarray]:
    q = np.array([0.3, 1.4]) + rng.normal(0, 0.1, 2)
    qd = rng.normal(0, 0.5, 2)
    x = kin.tip_position(q, TABLE1_TRUE)
    return {
        "q": q,
        "qd": qd,
        "x": x,
        "xd": kin.jacobian(q, TABLE1_TRUE) @ qd,
        "x_des": x + rng.normal(0, 0.003, 2),
        "xd_des": rng.normal(0, 0.1, 2),
        "xdd_des": rng.normal(0, 0.3, 2),
    }


def test_every_registered_controller_has_a_shipped_scenario():
    assert set(REGISTRY) == set(ALL_CONTROLLER_SCENARIOS)
    for name, cls in REGISTRY.items():
        assert cls.name == name
        assert controller(name).name == name


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_torque_is_the_nominal_jacobian_transpose_times_the_force(name):
    ctrl = controller(name)
    kw = inputs(np.random.default_rng(1))
    out = ctrl.step(**kw)
    J_hat = kin.jacobian(kw["q"], TABLE1_NOMINAL)
    np.testing.assert_allclose(out.tau, J_hat.T @ out.F, rtol=1e-12)
    np.testing.assert_allclose(
        out.s, (kw["xd"] - kw["xd_des"]) + ctrl.lam * (kw["x"] - kw["x_des"])
    )
    assert set(out.terms) == set(ctrl.term_names)


def f_hat(ctrl, kw) -> np.ndarray:
    _, M_x, H_x = dyn.task_space_model(kw["q"], kw["qd"], TABLE1_NOMINAL)
    edot = kw["xd"] - kw["xd_des"]
    return M_x @ (kw["xdd_des"] - ctrl.lam * edot) + H_x


def test_smc_is_eq_36():
    ctrl = controller("smc36")
    kw = inputs(np.random.default_rng(2))
    out = ctrl.step(**kw)
    expected = f_hat(ctrl, kw) - ctrl.K * np.sign(out.s) - ctrl.beta @ out.s
    np.testing.assert_allclose(out.F, expected, rtol=1e-12)


def test_fsmc_output_is_the_smooth_saturation_identity():
    """zmf F_p + smf F_n = F_hat - beta s - K (smf - zmf) (docs/paper.md)."""
    ctrl = controller("fsmc")
    rng = np.random.default_rng(3)
    for _ in range(50):
        kw = inputs(rng)
        kw["x_des"] = kw["x"] + rng.normal(0, 0.01, 2)
        out = ctrl.step(**kw)
        s = out.s
        expected = f_hat(ctrl, kw) - ctrl.beta @ s - ctrl.K * (smf(s) - zmf(s))
        np.testing.assert_allclose(out.F, expected, rtol=1e-10, atol=1e-9)


def test_fsmc_saturates_to_the_smc_law_outside_the_layer():
    ctrl = controller("fsmc")
    kw = inputs(np.random.default_rng(4))
    kw["xd_des"] = kw["xd"] - np.array([0.8, -0.9])  # s = edot + lambda e, |s| > 0.5
    kw["x_des"] = kw["x"]
    out = ctrl.step(**kw)
    np.testing.assert_allclose(out.F, f_hat(ctrl, kw) - ctrl.K * np.sign(out.s) - ctrl.beta @ out.s)


@pytest.mark.parametrize("name", ["afsmc61", "afsmc80", "shahnazi"])
def test_adaptation_moves_rho_toward_the_sign_of_s(name):
    ctrl = controller(name)
    kw = inputs(np.random.default_rng(5))
    kw["x_des"] = kw["x"]
    kw["xd_des"] = kw["xd"] - np.array([0.01, -0.02])  # s = (+0.01, -0.02)
    rho0 = ctrl.step(**kw).terms["rho"]
    for _ in range(200):
        rho = ctrl.step(**kw).terms["rho"]
    assert rho[0] > rho0[0] and rho[1] < rho0[1]


@pytest.mark.parametrize("name", ["afsmc61", "afsmc80"])
def test_eta_integrates_eq_77_by_explicit_euler(name):
    ctrl = controller(name)
    kw = inputs(np.random.default_rng(6))
    eta0 = ctrl.eta.copy()
    out = ctrl.step(**kw)
    psi = ctrl.rules.basis(out.s)
    np.testing.assert_allclose(
        ctrl.eta, eta0 + ctrl.dt * ctrl.delta[:, None] * out.s[:, None] * psi
    )
    np.testing.assert_allclose(out.terms["rho"], np.sum(eta0 * psi, axis=1))


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_reset_restores_the_adaptive_state_and_a_rerun_is_bit_identical(name):
    ctrl = controller(name)
    rng = np.random.default_rng(7)
    seq = [inputs(rng) for _ in range(30)]
    first = [ctrl.step(**kw).tau for kw in seq]
    assert len(ctrl.state_labels) == ctrl.state.size
    ctrl.reset()
    second = [ctrl.step(**kw).tau for kw in seq]
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_controllers_never_alias_the_callers_arrays(name):
    ctrl = controller(name)
    kw = inputs(np.random.default_rng(8))
    frozen = {k: v.copy() for k, v in kw.items()}
    state_before = ctrl.state
    out = ctrl.step(**kw)
    assert all(np.array_equal(kw[k], frozen[k]) for k in kw)  # inputs untouched
    tau = out.tau.copy()
    for v in kw.values():
        v += 1.0
    np.testing.assert_array_equal(out.tau, tau)  # outputs do not follow the inputs
    for arr in (out.F, out.tau, out.s, *out.terms.values()):
        assert not any(np.shares_memory(arr, v) for v in kw.values())
    if ctrl.state.size:
        assert not np.shares_memory(ctrl.state, state_before)


def test_shahnazi_adapts_more_parameters_than_afsmc80():
    assert (
        controller("shahnazi").adaptive_parameters > 3 * controller("afsmc80").adaptive_parameters
    )
    assert controller("afsmc80").adaptive_parameters == 10
    assert controller("afsmc61").adaptive_parameters == 14


def test_shahnazi_adapts_its_premise_and_afsmc80_keeps_its_premise_fixed():
    """[38] adapts "the parameters of the premise and sequel parts": centres and widths move;
    eq. (80) adapts the consequents eta only."""
    kw = inputs(np.random.default_rng(9))
    kw["x_des"] = kw["x"]
    kw["xd_des"] = kw["xd"] - np.array([0.03, -0.05])
    sh = controller("shahnazi")
    n = 2 * sh.M
    premise0 = sh.state[n : 3 * n].copy()
    af = controller("afsmc80")
    centres0, widths0 = af.rules.centres.copy(), af.rules.widths.copy()
    for _ in range(200):
        sh.step(**kw)
        af.step(**kw)
    moved = np.abs(sh.state[n : 3 * n] - premise0)
    assert moved[:n].max() > 1e-6 and moved[n:].max() > 1e-6  # centres and widths
    np.testing.assert_array_equal(af.rules.centres, centres0)
    np.testing.assert_array_equal(af.rules.widths, widths0)
    assert not np.array_equal(af.state, af.initial_state())
