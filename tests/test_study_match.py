"""``afsmc study match``: the distance of our table to the paper's, and the quick search end to
end: trial 0 is our reading, the search never ends farther than it on the fitted cells, and the
report gives the closest reading, its cells beside the paper's, the held-out score and the
claims under it."""

from __future__ import annotations

import csv
import math

import pytest

from afsmc.cli import main
from afsmc.paper.choices import readings
from afsmc.scenario.runs import load_checked
from afsmc.study.match import (
    CELLS,
    FIT_CELLS,
    HELD_OUT,
    PAPER_CELL,
    QUICK_MATCH,
    cell_name,
    distance,
    worst_ratio,
)
from afsmc.study.shared import PAPER_LAWS


def test_the_distance_is_zero_on_the_paper_table_and_one_a_decade_off():
    assert distance(dict(PAPER_CELL), CELLS) == 0.0
    off = {c: v * (10.0 if i % 2 else 0.1) for i, (c, v) in enumerate(PAPER_CELL.items())}
    assert distance(off, CELLS) == pytest.approx(1.0)
    assert worst_ratio(off) == pytest.approx(10.0)


def test_every_step_is_fitted_on_one_cell_and_judged_on_the_other():
    assert sorted(FIT_CELLS + HELD_OUT) == sorted(CELLS)
    for step in {s for s, _ in CELLS}:
        assert [s for s, _ in FIT_CELLS].count(step) == 1
        assert [s for s, _ in HELD_OUT].count(step) == 1


@pytest.fixture(scope="module")
def match_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("match")
    code = main(["study", "match", "--quick", "--workers", "0", "--quiet", "--out", str(out)])
    assert code == 0
    return out


def test_the_first_reading_is_ours_and_the_search_ends_no_farther_on_the_fitted_cells(match_dir):
    with (match_dir / "match" / "trials.csv").open(encoding="utf-8") as f:
        trials = list(csv.DictReader(f))
    assert [int(t["trial"]) for t in trials] == list(range(QUICK_MATCH.trials))
    for name, value in readings().items():
        got = trials[0][name]
        assert (float(got) == pytest.approx(value, rel=1e-5) if isinstance(value, float)
                else got == str(value)), name
    fits = [float(t["fit"]) for t in trials]
    for t in trials:
        cells = {c: float(t[cell_name(c)]) for c in CELLS}
        assert float(t["fit"]) == pytest.approx(distance(cells, FIT_CELLS), rel=1e-4)
        assert all(0 < v <= 0.5 for v in cells.values())  # an error, at most max_error
    assert min(fits) <= fits[0] and math.isfinite(min(fits))


def test_the_closest_readings_scenarios_run(match_dir):
    for law in PAPER_LAWS:
        assert load_checked(match_dir / "match" / "closest" / f"{law}.yaml").controller.type == law


def test_the_report_gives_the_closest_reading_its_cells_the_held_out_score_and_the_claims(
        match_dir):
    text = (match_dir / "report.md").read_text(encoding="utf-8")
    assert "## Can any reading reproduce the paper's table?" in text
    assert "closes" in text and "held-out cells" in text
    assert ("no reading tried within the declared ranges reproduces" in text
            or "readings reproduce every cell within a factor of 2" in text)
    lines = text.splitlines()
    assert sum(line.startswith(("| 1 | smc36 |", "| 2 | fsmc |", "| 3-1 |", "| 3-2 |",
                                "| 3-3 |")) for line in lines) == len(CELLS)
    assert "| our reading |" in text and "| closest reading |" in text
    assert "| control_period |" in text and "| afsmc80.gamma_mode |" in text


@pytest.mark.parametrize("flag", [["--laws", "smc36"], ["--scenario", "step1_smc"]])
def test_match_takes_neither_laws_nor_a_scenario(flag, tmp_path, capsys):
    assert main(["study", "match", "--quick", "--out", str(tmp_path), *flag]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())
