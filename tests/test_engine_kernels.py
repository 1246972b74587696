"""The compiled kernels compute what the readable laws compute: one step over random states,
and whole runs (q, qd, tau, status) on the compiled engine against the readable loop."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from afsmc.arm import two_link_kernels as TL
from afsmc.arm.params import Payload
from afsmc.control import kernels as K
from afsmc.scenario.build import build
from afsmc.sim.simulate import simulate

from .conftest import random_states
from .helpers import ALL_CONTROLLER_SCENARIOS, shipped

REL = 1e-12  # numpy's exp/tanh and libm's differ in the last bit now and then (~1e-16)

VARIANTS = {name: (path, {}) for name, path in ALL_CONTROLLER_SCENARIOS.items()}
VARIANTS["osc"] = ("paper/step3_2_afsmc80.yaml", {"controller": {"type": "osc"}})
VARIANTS["afsmc80_tanh"] = ("paper/step3_2_afsmc80.yaml", {"controller.gamma_mode": "tanh"})
VARIANTS["afsmc61_9_rules"] = ("paper/step3_1_afsmc61.yaml",
                               {"controller.rules": {"count": 9, "half_range": 0.3}})


def close(a, b, rel: float = REL) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.abs(b).max())) if b.size else 1.0
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rel * scale))


def _controller(name: str, nominal_payload: Payload | None = None):
    path, sets = VARIANTS[name]
    c = build(shipped(path, duration=0.1, **sets)).controller
    c.set_nominal_payload(nominal_payload)
    return c


def kernel_step(c, q, qd, x, xd, ref, *, par=None):
    """One compiled control step of the paper arm's law ``c`` as the engine takes it: the
    closed-form nominal model (``two_link_kernels``), then the law's kernel. Returns None at a
    singular Jacobian (with its det), else (F, tau, s, terms, state)."""
    code, packed, st = K.pack(c)
    par = packed if par is None else par
    npar = np.zeros(TL.SIZE)
    TL.pack(npar, c.nominal.params, c.nominal.payload)
    det, a, b, cc, d, x11, x12, x22, H1, H2 = TL.task_space_model(npar, *q, *qd)
    if not abs(det) > npar[TL.SINGULAR] * np.hypot(a, cc) * np.hypot(b, d):
        return det
    J, Mx, Hx = np.array([[a, b], [cc, d]]), np.array([[x11, x12], [x12, x22]]), np.array([H1, H2])
    F, tau, s, null = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    terms = np.zeros((3, 2))
    K.law_step(code, par, st, np.asarray(q, float), np.asarray(qd, float), np.asarray(x, float),
               np.asarray(xd, float), np.asarray(ref, float), J, Mx, Hx,
               np.zeros((2, 2)), np.zeros(2), np.zeros(2), F, tau, s, terms, null,
               np.zeros((6, 2)), np.zeros((2, K.MAX_RULES)), np.zeros(max(K.MAX_RULES, st.size)))
    return F, tau, s, terms, st


#: how far the measurement is from the reference: s ~ 100 x this (lambda 35-70 1/s), so the
#: states fall inside each boundary layer and rule base (|s| < 0.05 m/s), between them and
#: far outside (|s| ~ 10 m/s)
ERROR_SCALES = (1e-4, 1e-3, 3e-3, 1e-1)


@pytest.mark.parametrize("name", sorted(VARIANTS))
@pytest.mark.parametrize("nominal_payload", [None, Payload(1.5, (0.1, -0.05))],
                         ids=["bare", "payload"])
def test_one_kernel_step_equals_the_readable_law_over_random_states(name, nominal_payload):
    c = _controller(name, nominal_payload)
    rng = np.random.default_rng(7)
    inside = 0
    for i, (q, qd) in enumerate(random_states(40, seed=3)):
        c.reset()
        c.state = c.state + rng.normal(0.0, 5.0, c.state.size) * (c.state != 0)
        ref = rng.normal(0.0, 0.5, 6)
        scale = ERROR_SCALES[i % len(ERROR_SCALES)]
        x, xd = ref[0:2] + scale * rng.normal(size=2), ref[2:4] + scale * rng.normal(size=2)
        got = kernel_step(c, q, qd, x, xd, ref)
        want = c.step(q=q, qd=qd, x=x, xd=xd, x_des=ref[0:2], xd_des=ref[2:4],
                      xdd_des=ref[4:6])
        F, tau, s, terms, st = got
        inside += bool(np.all(np.abs(s) < 0.05))
        assert close(F, want.F) and close(tau, want.tau) and close(s, want.s)
        for j, key in enumerate(c.term_names):
            assert close(terms[j], want.terms[key]), key
        assert close(st, c.state)
    assert inside >= 5  # the small errors did put s inside the layers


def test_a_kernel_refuses_the_singular_configuration_as_the_readable_law_does():
    c = _controller("afsmc80")
    det = kernel_step(c, (0.3, 0.0), (0.0, 0.0), np.zeros(2), np.zeros(2), np.zeros(6))
    assert abs(det) < 1e-12


@pytest.mark.skipif(numba.config.BOUNDSCHECK != 1, reason="indexes are checked only under "
                    "NUMBA_BOUNDSCHECK=1 (the second step of .ci/run)")
def test_under_bounds_checking_a_kernel_that_reads_past_its_parameters_raises():
    """The run that checks bounds really does: were the kernels loaded from a cache compiled
    without the check (numba does not key its cache on it), this read would pass."""
    c = _controller("afsmc80")
    _, par, _ = K.pack(c)
    short = par[:int(par[K.HEADER + K.GAINS.index("widths")])].copy()  # without the widths
    with pytest.raises(IndexError):
        kernel_step(c, (0.3, 1.2), (0.0, 0.0), np.zeros(2), np.zeros(2), np.zeros(6),
                    par=short)


def test_a_subclass_of_a_built_in_law_has_no_kernel():
    from afsmc.control.smc import SMC36

    class Louder(SMC36):
        def force(self, sl, model):
            F, terms = super().force(sl, model)
            return 2.0 * F, terms

    c = _controller("smc36")
    louder = Louder(nominal=c.nominal, lam=c.lam, dt=c.dt, K=c.K, beta=c.beta)
    assert K.supports(c) and not K.supports(louder)


RUNS = {
    **{name: (path, {}) for name, path in ALL_CONTROLLER_SCENARIOS.items()},
    "afsmc80_tanh": VARIANTS["afsmc80_tanh"],
    "grasp_nominal_updated": ("payload_grasp.yaml", {"plant.events": [
        {"t": 0.2, "grasp": {"mass": 2.0, "offset": [0.1, 0.05]}, "update_nominal": True},
        {"t": 0.4, "release": True, "update_nominal": True}]}),
    "grasp_unknown": ("payload_grasp.yaml", {"plant.events": [
        {"t": 0.0, "grasp": {"mass": 1.0, "offset": [0.1, 0.0]}},
        {"t": 0.3, "release": True}]}),
    "sensor_noise": ("paper/step3_2_afsmc80.yaml", {"noise.tip_position": 1e-4,
                                                    "noise.joint_position": 1e-4}),
    "nominal_fk": ("paper/step1_smc.yaml", {"controller.feedback": "nominal_fk"}),
    "torque_limit_substeps": ("paper/step3_3_shahnazi.yaml",
                              {"plant.torque_limit": [60.0, 30.0], "plant.substeps": 2}),
    "leaves_the_path": ("paper/step2_fsmc.yaml", {"max_error": 0.0284}),
    # effects the compiled engine once ran on the arms from an MJCF only
    "delay_quantization": ("paper/step3_2_afsmc80.yaml", {
        "plant.control_delay": 2, "noise.quantization.joint_position": 1e-4,
        "noise.quantization.tip_position": 1e-5}),
    "joint_effects": ("paper/step1_smc.yaml", {
        "plant.joint_damping": [0.5, 0.2], "plant.armature": [0.01, 0.02],
        "plant.substeps": 4}),
}


@pytest.mark.parametrize("name", sorted(RUNS))
def test_a_compiled_run_equals_the_readable_loop(name):
    path, sets = RUNS[name]
    scn = shipped(path, **{"duration": 0.5, **sets})
    ref = simulate(**build(scn).simulate_kwargs(), engine="readable")
    fast = simulate(**build(scn).simulate_kwargs())
    assert fast.info["engine"] == "compiled" and ref.info["engine"] == "readable"
    assert (fast.status, fast.message, fast.steps) == (ref.status, ref.message, ref.steps)
    assert [e.message for e in fast.events] == [e.message for e in ref.events]
    for key in ("q", "qd"):
        assert np.abs(fast.series[key] - ref.series[key]).max(initial=0.0) <= 1e-12, key
    for key in ("x", "xd", "e", "s", "F", "tau", "tau_ext", "x_des", "F_ext"):
        assert close(fast.series[key], ref.series[key]), key
    for key in ref.terms:
        assert close(fast.terms[key], ref.terms[key]), key
    assert fast.state_labels == ref.state_labels and close(fast.state, ref.state)
    if name == "leaves_the_path":
        assert ref.status == "failed" and "tracking error" in ref.message


def test_the_analytic_backend_falls_back_to_the_readable_loop_and_says_why():
    scn = shipped("paper/step1_smc.yaml", duration=0.05, **{"plant.backend": "analytic"})
    res = simulate(**build(scn).simulate_kwargs())
    assert res.info["engine"] == "readable" and "MuJoCo only" in res.info["engine_reason"]
