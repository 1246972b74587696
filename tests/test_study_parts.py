"""The studies' pieces on constructed rows: the tuning cost, 'reaches the paper', 'tracks up to',
and a Ctrl-C during tuning keeping the finished trials."""

from __future__ import annotations

import csv

import pytest

from afsmc.study.battery import tracked_up_to
from afsmc.study.dt import reached_period
from afsmc.study.shared import StudyInterrupted, StudyRunner
from afsmc.study.tune import CHATTER_LIMIT, TORQUE_LIMIT, TuneConfig, cost_of, run_tune


def _row(e=1e-5, chattering=1.0, tau=500.0, status="ok", **extra):
    return {"status": status, "max_abs_e_x": e, "max_abs_e_y": e / 2, "chattering": chattering,
            "max_abs_tau": tau, "max_abs_tau_1_late": tau / 2, "max_abs_tau_2_late": tau / 3,
            **extra}


def test_a_feasible_cost_is_the_worst_error_over_the_arms():
    assert cost_of([_row(e=1e-5), _row(e=3e-5)]) == pytest.approx(3e-5)


def test_breaking_a_limit_costs_more_than_any_feasible_set_and_more_for_a_larger_breach():
    small = cost_of([_row(chattering=1.1 * CHATTER_LIMIT)])
    large = cost_of([_row(chattering=2.0 * CHATTER_LIMIT, tau=1.5 * TORQUE_LIMIT)])
    assert 1.0 < small < large
    assert small == pytest.approx(1.1)


def test_a_failed_run_costs_more_than_any_breach():
    assert cost_of([_row(), _row(status="failed")]) == 101.0


def test_the_paper_is_reached_at_the_largest_period_within_both_errors():
    rows = [_row(e=4e-5, control_period=1e-3), _row(e=1e-5, control_period=5e-4),
            _row(e=1e-6, control_period=1e-4), _row(e=0.0, control_period=2e-3, status="failed")]
    assert reached_period(rows, (2e-5, 2e-5)) == 5e-4
    assert reached_period(rows, (1e-7, 1.0)) is None


def test_tracking_counts_the_levels_until_the_first_that_loses_a_millimetre():
    rows = [_row(e=1e-4), _row(e=9e-4), _row(e=2e-3), _row(e=1e-4)]
    assert tracked_up_to(rows) == 2
    assert tracked_up_to([_row(status="failed"), _row()]) == 0


class _StopsOnCall(StudyRunner):
    def __init__(self, stop_at: int) -> None:
        super().__init__(workers=0, quiet=True)
        self.calls, self.stop_at = 0, stop_at

    def run(self, items, **kw):
        self.calls += 1
        if self.calls == self.stop_at:
            raise StudyInterrupted("test")
        return super().run(items, **kw)


def test_a_ctrl_c_during_tuning_keeps_the_finished_trials_and_the_tuned_file(tmp_path):
    cfg = TuneConfig(trials=2, batch=1, train_arms=1, heldout_arms=1, duration=0.2,
                     laws=("fsmc", "afsmc80"))
    with pytest.raises(StudyInterrupted):
        run_tune(_StopsOnCall(stop_at=3), tmp_path, cfg)  # the first trial of afsmc80
    with (tmp_path / "trials.csv").open() as f:
        trials = list(csv.DictReader(f))
    assert [r["law"] for r in trials] == ["fsmc", "fsmc"]
    assert (tmp_path / "tuned" / "fsmc.yaml").is_file()
    assert not (tmp_path / "tuned" / "afsmc80.yaml").exists()


def test_a_law_beats_a_reference_where_it_tracks_better_or_the_reference_alone_failed():
    from afsmc.paper.claims import Condition, LawMetrics
    from afsmc.study.versus import beats, versus

    good, bad = LawMetrics(1e-5, 1.0, 100.0), LawMetrics(1e-4, 1.0, 100.0)
    assert beats(good, bad) and not beats(bad, good)
    assert beats(bad, None) and not beats(None, good) and not beats(None, None)
    conditions = [Condition("g", "a", {"mine": good, "afsmc80": bad, "smc36": good}),
                  Condition("g", "b", {"mine": None, "afsmc80": bad, "smc36": None}),
                  Condition("g", "c", {"mine": bad, "afsmc80": None})]
    got = {(v.law, v.reference): (v.wins, v.conditions) for v in versus(conditions)}
    assert got == {("mine", "afsmc80"): (2, 3), ("mine", "smc36"): (0, 2)}
