"""The benchmark runs end to end (a smoke run: no timing is asserted in CI)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from afsmc.bench import outside, suite
from afsmc.bench.figures import MET, NOT_MET, WITHIN_NOISE, Figure, Target, judge
from afsmc.bench.suite import _paper_scenario, solve_ivp_closed_loop, solve_ivp_per_period
from afsmc.cli import main
from afsmc.scenario.build import run

KEYS = ("bare_mj_step_us", "closed_loop_step_us", "loop_ratio", "controller_call_us",
        "adaptive_parameters", "fuzzy_rules", "logged_step_us", "logged_ratio",
        "mcap_messages_per_s", "solve_ivp_speedup", "batch_ratio", "batch_size",
        "sweep_arm_steps_per_s", "met", "figures", "verdicts")


def _quick(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--quiet", "--json", str(out)]) == 0
    return out


def test_a_quick_bench_writes_every_key_of_the_contract(tmp_path, capsys):
    res = json.loads(_quick(tmp_path).read_text())
    assert set(KEYS) <= set(res)
    assert set(res["loop_ratio"]) == {"smc19", "smc36", "fsmc", "afsmc61", "afsmc80", "shahnazi",
                                      "smc_boundary", "computed_torque", "super_twisting",
                                      "osc"}
    assert set(res["engine"].values()) == {"compiled"}
    assert res["batch_ratio"] > 0 and res["sweep_arm_steps_per_s"] > 0
    assert all(v > 0 for v in res["closed_loop_step_us"].values())
    assert res["adaptive_parameters"]["smc36"] == 0
    assert res["adaptive_parameters"]["afsmc80"] == 10  # 2 axes x 5 rules
    assert res["fuzzy_rules"]["afsmc61"] == 7
    assert res["mcap_messages"] > 0 and res["solve_ivp_finished"]
    assert "loop_ratio" in capsys.readouterr().out
    assert set(res["arms"]) == {"puma560", "ur5e"}  # the spatial arms, each to its own step
    assert set(res["poses"]) == {"puma560", "ur5e"}  # and their pose tasks, beside them
    assert {"loop_ratio[ur5e_pose]", "batch_ratio[puma560_pose]"} <= set(res["figures"])
    for row in res["arms"].values():
        assert row["bare_mj_step_us"] > 0 and row["loop_step_us"] > row["bare_mj_step_us"]
        assert row["batch_step_us"] > 0 and row["logged_step_us"] > row["loop_step_us"]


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


def test_a_figure_is_its_median_and_the_spread_of_its_repeats():
    fig = Figure.of([1.2, 1.0, 1.4, 1.1, 1.3])
    assert (fig.median, fig.n, fig.min, fig.max) == (1.2, 5, 1.0, 1.4)
    assert (fig.low, fig.high) == pytest.approx((1.1, 1.3))  # the quartiles
    assert fig.text() == "1.20 (IQR 1.10-1.30, n=5)"
    stalled = Figure.of([1.2, 1.2, 1.2, 1.2, 9.0])  # one repeat on a stalled VM
    assert stalled.spread == 0 and stalled.max == 9.0
    assert Figure.from_dict(fig.as_dict()) == fig


def test_a_target_is_met_only_when_the_spread_cannot_reach_it():
    at_most = Target(1.5)
    assert judge(Figure.of([1.1, 1.2, 1.3]), at_most) == MET          # IQR 0.1, 0.3 away
    assert judge(Figure.of([0.6, 1.2, 1.8]), at_most) == WITHIN_NOISE  # IQR 0.6, 0.3 away
    assert judge(Figure.of([1.6, 1.7, 1.8]), at_most) == NOT_MET
    assert judge(Figure.of([1.2, 1.6, 1.9]), at_most) == WITHIN_NOISE  # the median misses
    at_least = Target(10.0, at_most=False)
    assert judge(Figure.of([70, 72, 75]), at_least) == MET
    assert judge(Figure.of([5, 6, 7]), at_least) == NOT_MET


def test_the_quick_bench_judges_every_target_and_a_quick_run_passes_none(tmp_path):
    res = json.loads((_quick(tmp_path)).read_text())
    assert set(res["verdicts"]) == set(res["met"])
    for key in ("bare_mj_step_us", "batch_ratio", "logged_ratio", "sweep_wall_s",
                "solve_ivp_speedup", "loop_ratio[afsmc80]"):
        fig = Figure.from_dict(res["figures"][key])
        assert fig.low <= fig.median <= fig.high
    # a quick bench runs 8 members and 5 sweep runs: those targets cannot be met by it
    assert res["verdicts"][next(k for k in res["verdicts"] if k.startswith("batch_ratio"))] \
        == NOT_MET
    arm_verdicts = [v for k, v in res["verdicts"].items() if k.startswith(("puma560", "ur5e"))]
    assert len(arm_verdicts) == 6 and set(arm_verdicts) == {NOT_MET}  # quick: nothing real


def test_the_arms_logged_run_is_the_shipped_scenario_whole_with_its_events():
    from afsmc.bench.arms import _scenario

    whole, short = _scenario("ur5e", None), _scenario("ur5e", 1.0)
    assert whole.duration == 4.0 and len(whole.plant.events) == 2
    assert short.duration == 1.0 and not short.plant.events


def test_the_outside_figure_is_the_per_step_difference_of_two_whole_runs(monkeypatch):
    """Start-up differs per process (0.3 s here, 0.1 s there); the pair's difference removes
    it only when it is the same in both runs, so the figure is the per-step slope."""
    startups = iter([0.3, 0.3, 0.1, 0.1])

    def fake_wall(args: list[str]) -> float:
        duration = float(next(a for a in args if a.startswith("duration=")).split("=")[1])
        return next(startups) + duration / 5e-4 * 12e-6  # 12 µs a logged step

    monkeypatch.setattr(outside, "command_wall_s", fake_wall)
    monkeypatch.setattr(suite, "bare_mj_step_us", lambda steps, repeats: 6.0)
    figures = outside.outside_logged(short_s=2.0, long_s=82.0, repeats=2)
    assert figures["outside_logged_step_us"].median == pytest.approx(12.0)
    assert figures["outside_logged_step_us"].n == 2
    assert figures["outside_logged_ratio"].median == pytest.approx(2.0)


def test_a_whole_command_is_timed_as_the_user_runs_it():
    assert outside.command_wall_s(["--version"]) > 0
    with pytest.raises(RuntimeError, match="exited 2"):
        outside.command_wall_s(["run", "no_such_scenario"])
