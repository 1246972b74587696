"""The compiled engine of any arm: its kernels against the readable laws, its runs against the
readable loop, a batch member against the same run alone, and the validator's rerun."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm import task_kernels as TK
from afsmc.control import kernels as LK
from afsmc.control.registry import REGISTRY
from afsmc.scenario.build import build as build_arm
from afsmc.scenario.build import run as run_arm
from afsmc.scenario.runs import run_batch as run_arm_batch

from .helpers import arm_scenario

LAWS = sorted(REGISTRY)


def _scenario(name: str, **changes):
    return arm_scenario(name, events=False, **changes)


def _random_task(rng, m: int, n: int, singular: bool = False):
    J = rng.standard_normal((m, n))
    if singular:
        J[-1] = J[0] * (1 + 1e-5)
    A = rng.standard_normal((n, n))
    M = A @ A.T + np.eye(n)
    return J, rng.standard_normal((m, n)), M, rng.standard_normal(n), rng.standard_normal(n)


@pytest.mark.parametrize(("m", "n"), [(3, 6), (2, 3), (3, 3), (3, 7)])
def test_task_space_kernel_equals_numpys_algebra_including_the_pseudo_inverse(m, n):
    rng = np.random.default_rng(m * 10 + n)
    for trial in range(60):
        J, Jdot, M, h, qd = _random_task(rng, m, n, singular=trial % 4 == 0)
        MinvJT, Minv_h = np.linalg.solve(M, J.T), np.linalg.solve(M, h)
        Mx, Hx, Jbar, NT = np.zeros((m, m)), np.zeros(m), np.zeros((n, m)), np.zeros((n, n))
        reg, sigma = TK.task_space(J, Jdot, MinvJT, Minv_h, qd, 1e-2, Mx, Hx, Jbar, NT,
                                   np.zeros((7, m, m)))
        A = J @ MinvJT
        sv = np.linalg.svd(A, compute_uv=False)
        expected_reg = bool(sv[-1] < 1e-2 * sv[0])
        Mx_np = np.linalg.pinv(A, rcond=1e-2) if expected_reg else np.linalg.inv(A)
        assert reg == expected_reg
        assert np.abs(Mx - Mx_np).max() <= 1e-12 * np.abs(Mx_np).max()
        H_np = Mx_np @ (J @ Minv_h - Jdot @ qd)
        assert np.abs(Hx - H_np).max() <= 1e-11 * max(1.0, np.abs(H_np).max())
        Jbar_np = MinvJT @ Mx_np
        assert np.allclose(NT, np.eye(n) - J.T @ Jbar_np.T, rtol=0, atol=1e-11)
        s_np = np.linalg.svd(J, compute_uv=False)
        assert abs(sigma - s_np[-1]) <= 1e-11 * s_np[0]


#: each law's gains, as its ``configure`` takes them
GAINS = {"smc19": ("K",), "smc36": ("K", "beta"), "smc_boundary": ("K", "beta", "phi"),
         "fsmc": ("K", "beta", "half_width"), "afsmc61": ("beta", "rules", "delta", "eta0"),
         "afsmc80": ("beta", "rules", "delta", "eta0", "Gamma", "gamma_mode", "gamma_width"),
         "shahnazi": ("beta", "rules", "delta", "eta0", "delta_c", "delta_w", "kP0", "kI0",
                      "gamma_p", "gamma_i", "zeta_min"),
         "computed_torque": ("Kp", "Kd"), "super_twisting": ("k1", "k2", "beta"),
         "osc": ("stiffness", "damping_ratio")}


def _per_axis_law(law, mode: str = "sign"):
    """The same law with every per-axis gain and rule base different on each axis (so that a
    kernel reading another axis's gain, or another law's slot, gives other numbers) and a
    coupled, non-diagonal beta."""
    from afsmc.control.fuzzy import RuleBase

    m = law.m
    k = np.linspace(0.7, 1.3, m)
    gains = {}
    for name in GAINS[law.name]:
        if name == "beta":
            b = np.diag(law.beta.diagonal() * k)
            gains[name] = b + 0.1 * b[0, 0] * (np.ones((m, m)) - np.eye(m))
        elif name == "rules":
            r = law.rules if hasattr(law, "rules") else RuleBase(
                law._init[law.m * law.M:2 * law.m * law.M].reshape(m, law.M),
                law._init[2 * law.m * law.M:3 * law.m * law.M].reshape(m, law.M), law.terms)
            gains[name] = RuleBase(r.centres * k[:, None], r.widths * k[:, None], r.terms)
        elif name == "eta0":
            eta0 = law._eta0 if hasattr(law, "_eta0") else law._init[:m * law.M].reshape(m, -1)
            gains[name] = eta0 * k[::-1, None]
        elif name in ("kP0", "kI0"):
            gains[name] = 5.0 * k
        elif name == "gamma_mode":
            gains[name] = mode
        elif name in ("half_width", "gamma_width", "zeta_min"):
            gains[name] = getattr(law, name)
        else:
            gains[name] = getattr(law, name) * k
    return type(law)(nominal=law.nominal, lam=law.lam * k[::-1], dt=law.dt,
                     posture=law.posture, kp=law.kp, kd=law.kd, **gains)


#: how far the measurement is from the reference: s ~ 30-100 x this, inside each boundary
#: layer and rule base, between them, and far outside
ERROR_SCALES = (1e-4, 1e-3, 3e-3, 1.0)


@pytest.mark.parametrize("law_name", [*LAWS, "afsmc80_tanh"])
@pytest.mark.parametrize("arm", ["puma_circle", "three_link_circle"])
def test_each_law_kernel_step_equals_the_readable_step(arm, law_name):
    name = law_name.removesuffix("_tanh")
    scn = _scenario(arm, controller={"type": name}, duration=0.1)
    setup = build_arm(scn)
    nominal, ch = setup.controller.nominal, setup.plant.chain
    law = _per_axis_law(setup.controller, "tanh" if law_name.endswith("_tanh") else "sign")
    rng = np.random.default_rng(len(law_name))
    for i in range(8):
        q = setup.q0 + 0.1 * rng.standard_normal(ch.n)
        qd = rng.standard_normal(ch.n)
        ref = 0.1 * rng.standard_normal(3 * ch.m)
        scale = ERROR_SCALES[i % len(ERROR_SCALES)]
        x = ref[:ch.m] + scale * rng.standard_normal(ch.m)
        xd = ref[ch.m:2 * ch.m] + scale * rng.standard_normal(ch.m)
        law.state = law.state + 0.5 * rng.standard_normal(law.state.size)
        code, par, st = LK.pack(law)
        tm = nominal.at(q, qd)
        out = law.step(q=q, qd=qd, x=x, xd=xd, x_des=ref[:ch.m], xd_des=ref[ch.m:2 * ch.m],
                       xdd_des=ref[2 * ch.m:], model=tm)
        Mv = np.zeros(ch.n)
        LK.posture_vector(par, q, qd, Mv)
        Mv = tm.M @ Mv
        F, tau, s = np.zeros(ch.m), np.zeros(ch.n), np.zeros(ch.m)
        terms, null = np.zeros((3, ch.m)), np.zeros(ch.n)
        LK.law_step(code, par, st, q, qd, x, xd, ref, tm.J, tm.M_x, tm.H_x, tm.N_T, Mv,
                    tm.h.copy(), F, tau, s, terms, null, np.zeros((6, ch.m)),
                    np.zeros((ch.m, max(1, int(par[6])))), np.zeros(max(1, st.size)))
        scale = 1.0 + np.abs(out.tau).max()
        assert np.abs(tau - out.tau).max() <= 1e-12 * scale
        assert np.abs(F - out.F).max() <= 1e-12 * (1.0 + np.abs(out.F).max())
        assert np.array_equal(s, out.s) or np.abs(s - out.s).max() <= 1e-15
        for i, key in enumerate(law.term_names):
            assert np.abs(terms[i] - out.terms[key]).max() <= 1e-12 * scale, key
        assert np.abs(null - out.terms["nullspace"]).max() <= 1e-12 * scale
        if law.state.size:
            assert np.abs(st - law.state).max() <= 1e-12 * (1.0 + np.abs(law.state).max())


def test_a_compiled_run_follows_the_readable_loop_through_a_grasp_and_a_release():
    scn = _scenario("ur5e_grasp", duration=0.3, **{"plant.events": [
        {"t": 0.1, "grasp": {"mass": 1.5, "offset": [0.0, 0.0, 0.05]}},
        {"t": 0.2, "release": True, "update_nominal": True}]})
    fast, slow = run_arm(scn, engine="compiled"), run_arm(scn, engine="readable")
    assert fast.info["arm_engine"] == "compiled" and slow.info["arm_engine"] == "readable"
    assert fast.status == slow.status == "ok"
    assert np.abs(fast.q - slow.q).max() < 1e-12
    assert np.abs(fast.tau - slow.tau).max() < 1e-9
    assert np.abs(fast.state - slow.state).max() < 1e-9
    assert [e.message for e in fast.events] == [e.message for e in slow.events]
    assert fast.info["sigma_min"] == pytest.approx(slow.info["sigma_min"], rel=1e-12)


def test_a_batch_member_is_bit_for_bit_the_same_run_alone():
    scns = [_scenario("three_link_circle", duration=0.2,
                      **{"nominal.mass_scale": scale,
                         "plant.payload": {"mass": mass, "offset": [0.0, 0.0, 0.0]}})
            for scale, mass in ((0.8, 0.0), (1.2, 0.5), (1.0, 0.2))]
    batch = run_arm_batch(scns)
    for scn, member in zip(scns, batch, strict=True):
        alone = run_arm(scn, engine="compiled")
        for key in ("q", "qd", "tau", "x", "F", "s"):
            assert np.array_equal(member.series[key], alone.series[key]), key
        assert np.array_equal(member.state, alone.state)
    assert not np.array_equal(batch[0].tau, batch[1].tau)  # the members differ


def test_a_failing_member_stops_alone_and_the_others_run_on():
    good = _scenario("three_link_circle", duration=0.2)
    bad = _scenario("three_link_circle", duration=0.2, max_error=1e-6,
                    **{"initial.tip_offset": [0.01, 0.0]})
    first, second = run_arm_batch([bad, good])
    assert first.status == "failed" and "tracking error" in first.message
    assert second.status == "ok"
    assert np.array_equal(second.q, run_arm(good, engine="compiled").q)


def test_a_law_with_a_replaced_method_runs_on_the_readable_loop(monkeypatch):
    from afsmc.scenario import build as build_module

    scn = _scenario("three_link_circle", duration=0.05)
    real = build_module.build

    def patched(s):
        setup = real(s)
        names = setup.controller.term_names
        setup.controller.force = lambda sl, tm: (  # type: ignore[method-assign]
            sl.F_hat, {k: np.zeros_like(sl.s) for k in names})
        return setup

    monkeypatch.setattr(build_module, "build", patched)
    result = run_arm(scn)
    assert result.info["arm_engine"] == "readable"
    assert "no compiled kernel" in result.info["engine_reason"]


def test_validate_reruns_a_compiled_log_exactly(tmp_path):
    from afsmc.check.validate import validate_log
    from afsmc.log.logged_run import run_and_log

    scn = _scenario("three_link_circle", duration=0.2)
    out = tmp_path / "run.mcap"
    assert run_and_log(scn, out).result.info["arm_engine"] == "compiled"
    report = validate_log(out)
    checks = {c.name: c for c in report.checks}
    assert report.ok
    assert checks["trajectory_q"].value == 0.0 and checks["trajectory_tau"].value == 0.0


def test_the_engines_chain_jacobians_equal_mujocos_bit_for_bit_in_a_batch_model():
    """J and dJ/dt on a member's own dofs (O(n), not mj_jac's O(nv)) are mj_jac's and
    mj_jacDot's numbers, for every member of a batch of arms side by side."""
    from afsmc.arm.chain import arm_source
    from afsmc.sim.chain_jacobian import point_jacobian, point_jacobian_dot
    from afsmc.sim.members import MemberModels
    from afsmc.sim.plant import MjcfPlant

    plants = [MjcfPlant(arm_source("puma560"), timestep=0.001) for _ in range(3)]
    models = MemberModels.batch(plants, [None] * 3)
    m, d = models.true_model, models.true_data
    rng = np.random.default_rng(7)
    axes = np.array((*models.chain.axes, 3, 4, 5, 6, 7), dtype=np.int64)  # a pose's rows,
    turn = np.linalg.qr(rng.standard_normal((3, 3)))[0][:2]  # and a pointed axis's
    for _ in range(5):
        d.qpos[:], d.qvel[:] = rng.uniform(-2, 2, m.nq), rng.uniform(-3, 3, m.nv)
        mujoco.mj_forward(m, d)
        for b in range(3):
            dofs, (tool, body) = models.layout[b, 1], models.tools[b, :2]
            point = d.site_xpos[tool] if models.chain.tool_kind == "site" else d.xpos[tool]
            jacp, jdot = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            jacr, jrdot = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jac(m, d, jacp, jacr, point, body)
            mujoco.mj_jacDot(m, d, jdot, jrdot, point, body)
            J, Jd = np.zeros((len(axes), len(dofs))), np.zeros((len(axes), len(dofs)))
            point_jacobian(d.cdof, d.subtree_com, models.roots[b, 0], point.copy(), dofs, axes, J,
                           turn)
            point_jacobian_dot(d.cdof, d.cdof_dot, d.cvel, d.subtree_com, models.roots[b, 0],
                               body, point.copy(), dofs, axes, Jd, turn)
            assert np.array_equal(J[:-2], np.vstack([jacp, jacr])[np.ix_(axes[:-2], dofs)])
            assert np.array_equal(Jd[:-2], np.vstack([jdot, jrdot])[np.ix_(axes[:-2], dofs)])
            np.testing.assert_allclose(J[-2:], turn @ jacr[:, dofs], rtol=0, atol=1e-14)
            np.testing.assert_allclose(Jd[-2:], turn @ jrdot[:, dofs], rtol=0, atol=1e-14)
            others = np.setdiff1d(np.arange(m.nv), dofs)
            assert not jacp[:, others].any()  # the member's point moves with its own dofs only
