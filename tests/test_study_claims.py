"""The claims' verdict logic on constructed numbers: each claim both ways, n/a, the counts."""

from __future__ import annotations

import pytest

from afsmc.paper.claims import CHATTER_RATIO, CLAIMS, Condition, LawMetrics, judge, tally
from afsmc.study.report import count_table, verdict_table

CLAIM = {c.key: c for c in CLAIMS}


def _laws(errors=None, chattering=None, torque=None) -> dict[str, LawMetrics | None]:
    """The paper's story by default: errors falling along the chain, only SMC chattering,
    the adaptive laws with the smallest torques, AFSMC (80) better than Shahnazi."""
    e = {"smc36": 5e-4, "fsmc": 1e-4, "afsmc61": 5e-5, "afsmc80": 2e-5, "shahnazi": 3e-5}
    c = {"smc36": 500.0, "fsmc": 0.1, "afsmc61": 0.1, "afsmc80": 0.2, "shahnazi": 0.1}
    t = {"smc36": 400.0, "fsmc": 100.0, "afsmc61": 90.0, "afsmc80": 80.0, "shahnazi": 95.0}
    e.update(errors or {})
    c.update(chattering or {})
    t.update(torque or {})
    return {law: LawMetrics(e[law], c[law], t[law]) for law in e}


def _verdict(key: str, **kw) -> str:
    return judge(CLAIM[key], Condition("test", "constructed", _laws(**kw))).status


def test_every_claim_holds_on_the_papers_story():
    assert all(judge(c, Condition("test", "paper story", _laws())).status == "holds"
               for c in CLAIMS)


@pytest.mark.parametrize("swap", [("smc36", "fsmc"), ("fsmc", "afsmc61"), ("afsmc61", "afsmc80")])
def test_the_error_order_fails_when_any_neighbouring_pair_is_swapped(swap):
    a, b = swap
    base = _laws()
    assert _verdict("error_order", errors={a: base[b].error, b: base[a].error}) == "does not hold"


def test_the_error_order_fails_on_a_tie():
    assert _verdict("error_order", errors={"afsmc61": 2e-5}) == "does not hold"


def test_afsmc80_beats_shahnazi_only_with_a_smaller_error():
    assert _verdict("afsmc80_beats_shahnazi", errors={"shahnazi": 1e-5}) == "does not hold"
    assert _verdict("afsmc80_beats_shahnazi", errors={"shahnazi": 2.1e-5}) == "holds"


def test_smc_chatters_needs_the_ratio_against_the_most_chattering_fuzzy_law():
    just_below = 500.0 / CHATTER_RATIO * 1.01
    assert _verdict("smc_chatters", chattering={"afsmc80": just_below}) == "does not hold"
    assert _verdict("smc_chatters", chattering={"afsmc80": just_below / 1.02}) == "holds"
    assert _verdict("smc_chatters", chattering={"shahnazi": 1e3}) == "holds"  # not a fuzzy law


def test_smaller_torques_fails_when_either_afsmc_law_reaches_fsmc_or_smc():
    assert _verdict("afsmc_smaller_torques", torque={"afsmc61": 100.0}) == "does not hold"
    assert _verdict("afsmc_smaller_torques", torque={"smc36": 85.0}) == "does not hold"
    assert _verdict("afsmc_smaller_torques", torque={"fsmc": 90.5}) == "holds"


def test_a_failed_law_makes_only_the_claims_that_compare_it_not_applicable():
    laws = _laws()
    laws["shahnazi"] = None
    cond = Condition("battery", "torque_limit = 50", laws)
    status = {c.key: judge(c, cond).status for c in CLAIMS}
    assert status == {"error_order": "holds", "afsmc80_beats_shahnazi": "n/a",
                      "smc_chatters": "holds", "afsmc_smaller_torques": "holds"}


def test_the_count_says_holds_in_n_of_m_judged_and_how_many_were_not_judged():
    swapped = _laws(errors={"smc36": 1e-6})
    failed = _laws()
    failed["smc36"] = None
    conds = [Condition("control period", "1 ms", _laws()),
             Condition("control period", "0.5 ms", swapped),
             Condition("battery", "x", failed)]
    assert tally([judge(CLAIM["error_order"], c) for c in conds]) == (1, 2, 1)
    table = count_table(conds)
    row = next(line for line in table.splitlines() if line.startswith("| error SMC"))
    assert "| 1 of 2 | 0 of 0 (1 n/a) | 1 of 2 (1 n/a) |" in row
    assert verdict_table(conds).count("\n") == 4  # header, rule, three conditions
