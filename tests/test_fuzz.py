"""The seeded fuzz of afsmc validate: a right log always validates, a tampered one never does.

The suite runs a few cases; ``python -m afsmc.check.fuzz --runs 200`` runs many (README).
"""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.check import fuzz
from afsmc.check.fuzz import BASES, Case, Outcome, draw

SUITE_RUNS = 6  # about 17 s on two cores (the fuzz itself runs many: README)


def test_every_seeded_case_that_ends_ok_validates_and_its_tampered_log_does_not():
    outcomes = fuzz.fuzz(SUITE_RUNS, seed=2026, max_duration=0.6)
    ended_ok = [o for o in outcomes if o.status == "ok"]
    assert len(ended_ok) >= SUITE_RUNS // 2  # the fuzz validated something, of every kind:
    assert any(o.friction for o in ended_ok) and any(not o.friction for o in ended_ok)
    assert {dict(o.case.overrides)["log.every"] > 1 for o in ended_ok} == {True, False}
    broken = [(o.case.command(), o.verdict, o.failed, o.tampered) for o in outcomes if o.broken]
    assert not broken
    assert {o.tampered for o in ended_ok if not o.friction} == {"FAIL"}


def test_the_same_seed_draws_the_same_cases_and_another_seed_others():
    def cases(seed: int) -> list[Case]:
        rng = np.random.default_rng(seed)
        return [draw(rng) for _ in range(5)]

    assert cases(3) == cases(3) and cases(3) != cases(4)


def test_the_draws_cover_every_law_period_thinning_effect_event_trajectory_and_noise():
    cases = [draw(np.random.default_rng(i)) for i in range(300)]
    keys = [dict(c.overrides) for c in cases]
    assert {c.base for c in cases} == set(BASES)
    assert {k["dt"] for k in keys} == {0.0005, 0.001, 0.002}
    assert {k["log.every"] for k in keys} >= {1, 2, 5, 10}
    for key in ("plant.links", "plant.joint_damping", "plant.armature", "plant.control_delay",
                "plant.torque_limit", "plant.joint_friction", "plant.payload", "plant.events",
                "controller.feedback", "noise.tip_position",
                "noise.quantization.joint_position"):
        assert any(key in k for k in keys), key
    kinds = {k["trajectory"]["type"] for k in keys if "trajectory" in k}
    assert kinds == {"figure_eight", "minimum_jerk", "hold"}  # and the paper circle otherwise
    assert any(len(k.get("plant.events", [])) == 2 for k in keys)  # a grasp, then a release


@pytest.mark.parametrize(("verdict", "tampered", "friction", "broken"), [
    ("ok", "FAIL", False, False),
    ("FAIL", "FAIL", False, True),  # a right log that fails
    ("incomplete", "FAIL", False, True),  # a right log without friction must validate ok
    ("ok", "ok", False, True),  # a tampered log that passes
    ("ok", "incomplete", False, True),
    ("incomplete", "incomplete", True, False),  # friction: nothing integrates the motion
    ("FAIL", "FAIL", True, True),
    ("incomplete", "ok", True, True),
])
def test_a_case_is_broken_when_a_right_log_does_not_validate_or_a_tampered_one_does(
        verdict, tampered, friction, broken):
    case = Case("paper/step1_smc.yaml", (("duration", 0.5),))
    assert Outcome(case, "ok", verdict, tampered, friction).broken is broken
    assert Outcome(case, "failed", verdict, tampered, friction).broken is False  # not a log


def test_the_fuzz_command_refuses_a_bad_count_with_one_line_and_exit_code_2(capsys):
    assert fuzz.main(["--runs", "0"]) == 2
    assert capsys.readouterr().err.strip() == "--runs: must be at least 1"
    assert fuzz.main(["--max-duration", "0.1"]) == 2
    assert "--max-duration" in capsys.readouterr().err


def test_a_case_prints_as_the_afsmc_run_command_that_makes_the_same_scenario():
    import shlex

    from afsmc.scenario.files import load_scenario, parse_overrides
    from afsmc.scenario.shipped import scenario_path

    case = draw(np.random.default_rng(7))
    words = shlex.split(case.command())
    assert words[:3] == ["afsmc", "run", case.base]
    sets = [w for i, w in enumerate(words) if i and words[i - 1] == "--set"]
    from_command = load_scenario(scenario_path(case.base), parse_overrides(sets))
    assert from_command == load_scenario(scenario_path(case.base), list(case.overrides))
