"""The benchmark runs end to end (a smoke run: no timing is asserted in CI)."""

from __future__ import annotations

import json

import numpy as np

from afsmc.bench.suite import _paper_scenario, solve_ivp_closed_loop, solve_ivp_per_period
from afsmc.cli import main
from afsmc.scenario.build import run

KEYS = ("bare_mj_step_us", "closed_loop_step_us", "loop_ratio", "controller_call_us",
        "adaptive_parameters", "fuzzy_rules", "logged_step_us", "logged_ratio",
        "mcap_messages_per_s", "solve_ivp_speedup", "batch_ratio", "batch_size",
        "sweep_arm_steps_per_s", "met")


def test_a_quick_bench_writes_every_key_of_the_contract(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--quiet", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert set(KEYS) <= set(res)
    assert set(res["loop_ratio"]) == {"smc19", "smc36", "fsmc", "afsmc61", "afsmc80", "shahnazi",
                                      "smc_boundary", "computed_torque", "super_twisting"}
    assert set(res["engine"].values()) == {"compiled"}
    assert res["batch_ratio"] > 0 and res["sweep_arm_steps_per_s"] > 0
    assert all(v > 0 for v in res["closed_loop_step_us"].values())
    assert res["adaptive_parameters"]["smc36"] == 0
    assert res["adaptive_parameters"]["afsmc80"] == 10  # 2 axes x 5 rules
    assert res["fuzzy_rules"]["afsmc61"] == 7
    assert res["mcap_messages"] > 0 and res["solve_ivp_finished"]
    assert "loop_ratio" in capsys.readouterr().out


def test_the_solve_ivp_alternative_integrates_the_same_closed_loop():
    """Continuous-time RK45 with the law inside the ODE vs our zero-order-hold loop on the
    analytic plant: the same arm, law and disturbance, so the motions agree closely."""
    scn = _paper_scenario("afsmc80", 0.05)
    ours = run(scn, backend="analytic")
    ivp = solve_ivp_closed_loop(scn)
    assert ivp["finished"]
    q_end = ivp["q_end"]
    assert np.abs(q_end - ours.q[-1]).max() < 5e-4  # measured 9e-5 after 50 ms
    assert np.abs(q_end - ours.q[0]).max() > 1e-3  # and the arm did move


def test_one_solve_ivp_per_control_period_reproduces_the_analytic_plant_run():
    """The sampled-data loop with scipy's RK45 (rtol 1e-6) over each period lands where our
    fixed-step RK4 analytic plant does: an independent check of the plant's integrator."""
    scn = _paper_scenario("afsmc80", 0.1)
    ours = run(scn, backend="analytic")
    zoh = solve_ivp_per_period(scn)
    assert zoh["q"].shape == ours.q.shape
    assert np.abs(zoh["q"] - ours.q).max() < 1e-9  # measured 1.5e-14 over 2 s
    assert np.abs(ours.q[-1] - ours.q[0]).max() > 1e-2
