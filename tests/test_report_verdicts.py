"""Each verdict sentence of the report, on constructed numbers: both outcomes, and the undecided
case where a run failed."""

from __future__ import annotations

import math

from afsmc.paper import verdicts as v

NAN = math.nan


def test_an_accuracy_claim_holds_only_when_the_first_run_tracks_more_precisely():
    assert "**holds**" in v.claim_line("A beats B", "accuracy", 1e-5, 2e-5)
    assert "**does not hold**" in v.claim_line("A beats B", "accuracy", 3e-5, 2e-5)
    assert "**undecided**" in v.claim_line("A beats B", "accuracy", NAN, 2e-5)


def test_a_chattering_claim_needs_the_index_a_factor_below_smcs_on_each_joint():
    smc = (500.0, 300.0)
    below = [c / v.CHATTER_FACTOR for c in smc]
    ok = (0.9 * below[0], 0.9 * below[1])
    assert "**holds**" in v.claim_line("no chatter", "chattering", ok, smc)
    one_joint = (0.9 * below[0], 1.1 * below[1])
    assert "**does not hold**" in v.claim_line("no chatter", "chattering", one_joint, smc)
    assert "**undecided**" in v.claim_line("no chatter", "chattering", (NAN, 1.0), smc)


def test_the_error_summary_counts_the_cells_and_names_the_smaller_ones():
    cells = [("SMC e_x", 5.0), ("SMC e_y", 0.25), ("FSMC e_x", 12.0), ("FSMC e_y", NAN)]
    text = v.error_ratio_summary(cells)
    assert "Of the 4 error cells" in text
    assert "larger than the paper's in 2 (5 to 12 times)" in text
    assert "smaller or equal in 1 (SMC e_y: 0.25)" in text
    assert "1 not computed" in text


def test_the_error_summary_says_none_is_smaller_when_every_cell_is_larger():
    text = v.error_ratio_summary([("a", 2.0), ("b", 3.0)])
    assert "larger than the paper's in 2 (2 to 3 times) and smaller or equal in 0." in text


def _smc(paper_band, swing):
    return v.smc_torque_paragraph(paper_band=paper_band, our_band=((-100, 300), (-200, 200)),
                                  swing=swing, K=(170, 150), K_source="Table 2's",
                                  chattering_smc=(500.0, 300.0), chattering_fsmc=(0.01, 0.02))


def test_a_paper_band_wider_than_the_switching_swing_implies_a_larger_gain():
    text = _smc(((1814, 3406), (6, 1249)), (675, 393))
    assert "wider than that on joint 1 and joint 2" in text and "larger K" in text
    assert "1592" in text and "K = (170, 150) N" in text


def test_a_paper_band_within_the_switching_swing_fits():
    text = _smc(((0, 500), (0, 300)), (675, 393))
    assert "fits within that bound on both joints" in text and "larger K" not in text


def _fsmc(ours, share):
    return v.fsmc_torque_paragraph(paper_max=(100.0, 20.0), ours_max=ours, robust_share=share)


def test_fsmc_torques_within_a_factor_of_two_are_said_to_be_so():
    assert "within a factor of 2 of the paper's on both joints" in _fsmc((80.0, 15.0),
                                                                          (0.01, 0.02))
    assert "on joint 1 only" in _fsmc((80.0, 5.0), (0.01, 0.02))
    assert "not within a factor of 2" in _fsmc((300.0, 5.0), (0.01, 0.02))


def test_the_torque_is_called_model_compensation_only_when_the_robust_share_is_small():
    assert "set by the arm and the path" in _fsmc((80.0, 15.0), (0.01, 0.02))
    assert "set by the arm" not in _fsmc((80.0, 15.0), (0.01, 0.3))


def test_a_torque_claim_holds_when_smaller_most_of_the_time_on_both_joints():
    def line(share):
        return v.torque_claim_line("A smaller", share, 0.9, (2.0, 0.5), (100.0, 20.0))

    assert "**holds**" in line((0.7, 0.6))
    assert "**does not hold**" in line((0.7, 0.4))
    assert "**undecided**" in line((NAN, NAN))
    assert "largest difference 2 / 0.5 N m, 2 % / 2.5 % of the peak" in line((0.7, 0.6))


def test_torques_closer_than_a_percent_of_the_peak_cannot_be_told_apart():
    line = v.torque_claim_line("A smaller", (0.3, 0.9), 1.0, (0.006, 0.006), (99.0, 15.0))
    assert "**cannot be told apart**" in line
    assert "**holds**" not in line and "**does not hold**" not in line


def test_the_shahnazi_sentence_follows_which_law_tracks_better():
    better = v.shahnazi_paragraph(err_shahnazi=1e-5, err_80=4e-5, params_shahnazi=34,
                                  params_80=10)
    worse = v.shahnazi_paragraph(err_shahnazi=8e-5, err_80=4e-5, params_shahnazi=34,
                                 params_80=10)
    assert "tracks better than AFSMC (80), the opposite" in better
    assert "tracks worse than AFSMC (80), as the paper" in worse
    assert "34 parameters against 10" in better


def test_each_baseline_is_compared_with_the_reference_by_its_own_ratio():
    lines = v.baseline_lines("AFSMC (80)", 2e-5, [("st", "super_twisting", 1e-7),
                                                  ("computed_torque", "computed_torque", 2e-4)])
    assert "st (super_twisting) tracks more precisely than AFSMC (80)" in lines[0]
    assert "- computed_torque tracks less precisely than AFSMC (80)" in lines[1]
    assert "10 times" in lines[1]


def _cost(c80, noise=0.02):
    return v.cost_paragraph(cost={"s": 10.0, "a61": 30.0, "a80": c80, "sh": 40.0},
                            spread={"s": 0.01, "a61": noise, "a80": 0.01, "sh": 0.01},
                            params={"a61": 14, "a80": 10, "sh": 34},
                            rules={"a61": 7, "a80": 5, "sh": 5},
                            smc="s", afsmc61="a61", afsmc80="a80", shahnazi="sh")


def test_the_cost_claim_holds_only_when_80_is_the_cheapest_adaptive_law():
    assert "**holds**" in _cost(20.0) and "against AFSMC (80)'s 20 us" in _cost(20.0)
    assert "**does not hold**" in _cost(35.0)


def test_the_cost_claim_is_undecided_when_the_difference_is_within_the_timing_noise():
    assert "**undecided** (a difference lies within the timing spread of 10 %)" in \
        _cost(29.0, noise=0.1)
    assert "**holds**" in _cost(29.0, noise=0.01)


def test_the_payload_sentence_checks_the_jump_against_the_offset_and_the_recovery():
    good = v.payload_paragraph([("grasp", 4.0, 0.1, 0.1005, 0.09), ("tool", 3.0, 0.15, 0.15, 0.1)])
    assert "At both events the error jumps by the payload's offset" in good
    assert "within 0.1 s of every event" in good
    bad = v.payload_paragraph([("grasp", 4.0, 0.1, 0.05, NAN)])
    assert "not at grasp t = 4 s" in bad and "never falls below 10 %" in bad
    assert "No payload event" in v.payload_paragraph([])


def test_prose_numbers_are_scientific_below_a_milli_and_whole_from_a_thousand():
    assert v.num(6.71e-5) == "6.71e-05" and v.num(0.5) == "0.5" and v.num(3406.0) == "3406"
    assert v.num(NAN) == "-"
