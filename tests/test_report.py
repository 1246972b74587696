"""The report is computed from its runs and scenarios: change a scenario and the text follows.

A small Reproduction record is built from short runs of the shipped scenarios (no logs, no
figures, no validation) and rendered; the paper's table in code is the only other source.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from afsmc.log.logged_run import run_and_log
from afsmc.paper.analysis import event_responses, model_force
from afsmc.paper.report import render_report
from afsmc.paper.reproduce import GROUP_RUNS, RUNS, run_scenario
from afsmc.paper.reproduction import Reproduction
from afsmc.paper.results import PAPER_RESULTS
from afsmc.scenario.build import make_trajectory
from afsmc.scenario.sources import nominal_params

DURATION = 0.4
#: payload events moved inside the short runs
EVENTS = {"payload_grasp": [("plant.events.0.t", 0.1), ("plant.events.1.t", 0.25)],
          "tool_change": [("plant.events.0.t", 0.15)]}
SCI = re.compile(r"^-?\d\.\d\de[+-]\d\d$")


def _reproduction(changes: dict[str, list[tuple[str, object]]] | None = None) -> Reproduction:
    rep = Reproduction(Path("unused"), groups={g: list(r) for g, r in GROUP_RUNS.items()})
    for name, relative in RUNS.items():
        overrides = [*EVENTS.get(name, []), *(changes or {}).get(name, [])]
        scn = run_scenario(relative, duration=DURATION, overrides=overrides)
        rep.scenarios[name] = scn
        rep.runs[name] = run_and_log(scn, None)
        rep.cost_us[name] = 10.0 + rep.runs[name].result.info["adaptive_parameters"]
    return rep


@pytest.fixture(scope="module")
def base() -> Reproduction:
    return _reproduction()


@pytest.fixture(scope="module")
def base_text(base) -> str:
    return render_report(base)


@pytest.fixture(scope="module")
def changed_text() -> str:
    return render_report(_reproduction({
        "step1": [("controller.K", [200.0, 120.0]), ("trajectory.radius", 0.25)],
        "step3-2": [("controller.rules.count", 7), ("controller.rules.half_range", 0.3),
                    ("controller.Gamma", [3.0, 3.0]), ("controller.delta", [1000.0, 1000.0])],
        "tool_change": [("plant.events.0.grasp.mass", 0.8),
                        ("plant.events.0.grasp.offset", [0.12, 0.0])],
    }))


def _row(text: str, run: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(f"| {run} |"))


def _table_after(text: str, marker: str) -> list[list[str]]:
    """The cells of the first Markdown table after the line that contains ``marker``."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if marker in line)
    rows = []
    for line in lines[start + 1:]:
        if line.startswith("|"):
            rows.append([c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]])
        elif rows:
            break
    return rows[2:]  # without the header and the rule


def test_the_gains_in_the_report_are_the_scenarios(base_text, changed_text):
    assert "K = (170, 150) N" in _row(base_text, "step1")
    assert "K = (200, 120) N" in _row(changed_text, "step1")
    assert "K = (170, 150) N" not in _row(changed_text, "step1")
    assert "other values in: step1 (K = (200, 120) N)" in changed_text
    assert "With the scenario's K = (200, 120) N the switching term" in changed_text
    assert "With Table 2's K = (170, 150) N the switching term" in base_text


def test_the_path_in_the_report_is_the_scenarios(base_text, changed_text):
    assert "a circle of radius 0.3 m about (1, 0.5) m" in base_text
    assert "a circle of radius 0.25 m about (1, 0.5) m, period 6.283 s (1 rad/s), phase 0 rad " \
           "(run step1)" in changed_text


def test_the_rule_base_and_gamma_in_the_report_are_the_scenarios(base_text, changed_text):
    assert "5 Gaussians (NB, NS, ZE, PS, PB) on s in [-0.2, 0.2] m/s, 0.1 m/s apart" in \
        _row(base_text, "step3-2")
    row = _row(changed_text, "step3-2")
    assert "7 Gaussians (NB, NM, NS, ZE, PS, PM, PB) on s in [-0.3, 0.3] m/s, 0.1 m/s apart" in row
    assert "Gamma = (3, 3) N" in row and "Gamma = (2, 2) N" in _row(base_text, "step3-2")
    assert "delta = (1000, 1000) N/m" in row and "delta = (2000, 2000) N/m" in \
        _row(base_text, "step3-2")


def test_the_payload_events_in_the_report_are_the_scenarios(base_text, changed_text):
    rows = _table_after(base_text, "## Payload experiments")
    assert [(r[0], r[2], r[3]) for r in rows] == [
        ("payload_grasp", "1.00e-01", "grasp 2 kg at offset (0.1, 0) m"),
        ("payload_grasp", "2.50e-01", "release 2 kg at offset (0.1, 0) m"),
        ("tool_change", "1.50e-01", "grasp 0.5 kg at offset (0.15, 0) m")]
    changed = _table_after(changed_text, "## Payload experiments")[2]
    assert changed[3] == "grasp 0.8 kg at offset (0.12, 0) m"
    assert float(changed[5]) == pytest.approx(0.12) and float(changed[6]) == \
        pytest.approx(0.12, rel=0.02)


def test_the_timing_and_convergence_window_in_the_report_are_the_runs(base_text):
    assert f"dt = 0.5 ms, duration {DURATION:g} s" in base_text
    assert f"t >= {DURATION / 2:g} s" in base_text


def test_each_error_ratio_is_ours_over_the_paper_and_the_summary_counts_the_same_cells(
        base_text):
    rows = _table_after(base_text, "the ratio ours / paper of each cell")
    assert [r[0] for r in rows] == [pr.step for pr in PAPER_RESULTS]
    ratios = []
    for r in rows:
        for paper, ours, ratio in ((r[3], r[4], r[5]), (r[6], r[7], r[8])):
            assert float(ratio) == pytest.approx(float(ours) / float(paper), rel=0.01)
            ratios.append(float(ratio))
    larger = sum(x > 1 for x in ratios)
    summary = next(line for line in base_text.splitlines() if line.startswith("Of the "))
    assert f"Of the {len(ratios)} error cells" in summary
    assert f"larger than the paper's in {larger}" in summary
    assert f"smaller or equal in {len(ratios) - larger}" in summary


@pytest.mark.parametrize("marker, first_number_column", [
    ("the ratio ours / paper of each cell", 3),
    ("Torques (the paper gives numbers", 3),
    ("## Baselines", 3),
    ("## Payload experiments", 5),
])
def test_every_measured_number_in_a_table_has_the_one_scientific_format(
        base_text, marker, first_number_column):
    rows = _table_after(base_text, marker)
    assert rows
    for row in rows:
        for cell in row[first_number_column:]:
            if cell in ("yes", "no"):
                continue
            for token in re.split(r" / |\.\.(?=-?\d)", cell):
                assert SCI.match(token) or token == "-", (marker, cell)


def test_the_report_cites_the_projects_paper_notes_and_nothing_outside_it(base_text):
    assert "docs/paper.md" in base_text
    assert "NOTES" not in base_text and "shared/" not in base_text
    assert (Path(__file__).parents[1] / "docs" / "paper.md").is_file()


def test_the_model_force_recomputed_from_the_log_is_the_one_smc_used(base):
    """F = F_hat - K sgn(s) - beta s, so F_hat = F + the two logged terms."""
    scn, r = base.scenarios["step1"], base.runs["step1"].result
    rows = np.arange(0, r.steps, 37)
    F_hat, tau_hat = model_force(r, rows, make_trajectory(scn.trajectory, 2), nominal_params(scn),
                                 scn.controller.lam)
    logged = r.F[rows] + r.terms["switching"][rows] + r.terms["damping"][rows]
    np.testing.assert_allclose(F_hat, logged, rtol=1e-9, atol=1e-9)
    assert not np.allclose(tau_hat, r.tau[rows])  # the switching term is really there


def test_a_grasp_moves_the_error_by_the_payload_offset(base, base_text):
    (grasp, release), (tool,) = (event_responses(base.runs[n].result)
                                 for n in ("payload_grasp", "tool_change"))
    assert (grasp.kind, release.kind, tool.kind) == ("grasp", "release", "grasp")
    assert grasp.jump == pytest.approx(0.1, rel=0.02)
    assert release.jump == pytest.approx(0.1, rel=0.02)
    assert tool.jump == pytest.approx(0.15, rel=0.02)
    assert "At all 3 events the error jumps by the payload's offset" in base_text


def test_the_validation_table_has_a_column_for_every_check_any_log_ran():
    from afsmc.check.validate import Check, ValidationReport
    from afsmc.paper.tables import validation_table

    model = dict(name="model", kind="model", p99=None, tolerance=1e-8,
                 detail="model vs analytic (rel.)")
    full = ValidationReport("a", [
        Check(value=1e-10, **model),
        Check(name="replay_q", kind="dynamic", value=2e-15, p99=1e-15, tolerance=1e-9,
              detail="one step (rad)")], [])
    thinned = ValidationReport("b", [
        Check(value=3e-10, **model),
        Check.not_applicable("replay_q", "dynamic", 1e-9, "the log keeps every 10th step")],
        [])
    table, legend = validation_table({"a": full, "b": thinned})
    header, _, row_a, row_b = table.splitlines()
    assert "replay_q p99 / max (rad)" in header and "model (rel.)" in header
    assert "1.00e-15 / 2.00e-15" in row_a and "| n/a |" in row_b
    assert "replay_q n/a: the log keeps every 10th step" in row_b
    assert row_a.endswith("| ok |") and row_b.endswith("| incomplete |")
    assert legend == ["- model: model vs analytic (rel.)", "- replay_q: one step (rad)"]


def test_law_timings_are_the_fastest_of_interleaved_rounds(base):
    from afsmc.paper.reproduce import time_laws

    names = ["step1", "step3-3"]
    cost, spread = time_laws({n: base.scenarios[n] for n in names},
                             {n: base.runs[n].result for n in names}, rounds=3, calls=50)
    assert set(cost) == set(names) and all(c > 0 for c in cost.values())
    assert all(s >= 0 for s in spread.values())
