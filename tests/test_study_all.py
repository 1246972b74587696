"""``afsmc study ...`` end to end on tiny sizes: each study's CSV, figure and the report."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.paper.claims import CLAIMS
from afsmc.scenario.runs import load_checked
from afsmc.study import suite
from afsmc.study.battery import EFFECTS, BatteryConfig
from afsmc.study.dt import DT_COLUMNS, DtConfig
from afsmc.study.shared import PAPER_LAWS
from afsmc.study.tune import TuneConfig

TINY = {
    "QUICK_DT": DtConfig(periods=(1e-3, 5e-4), duration=0.3),
    "QUICK_TUNE": TuneConfig(trials=2, batch=2, train_arms=1, heldout_arms=1, duration=0.3),
    "QUICK_BATTERY": BatteryConfig(duration=0.3, laws=("smc36", "afsmc80"), levels="ends"),
}


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("study")
    with pytest.MonkeyPatch.context() as mp:
        for name, cfg in TINY.items():
            mp.setattr(suite, name, cfg)
        code = main(["study", "all", "--quick", "--workers", "0", "--quiet", "--out", str(out)])
    assert code == 0
    return out


def test_the_dt_study_has_one_row_per_law_and_period_and_a_figure(study_dir):
    rows = _rows(study_dir / "dt" / "dt.csv")
    assert list(rows[0]) == list(DT_COLUMNS)
    assert {(r["law"], float(r["control_period"])) for r in rows} == {
        (law, p) for law in PAPER_LAWS for p in (1e-3, 5e-4)}
    assert all(r["status"] == "ok" and float(r["max_abs_e_x"]) > 0 for r in rows)
    assert (study_dir / "dt" / "dt.png").stat().st_size > 10_000


def test_smc_error_shrinks_with_the_control_period(study_dir):
    rows = {float(r["control_period"]): r for r in _rows(study_dir / "dt" / "dt.csv")
            if r["law"] == "smc36"}
    assert float(rows[5e-4]["max_abs_e_x"]) < float(rows[1e-3]["max_abs_e_x"])


def test_the_tune_study_writes_every_trial_and_runnable_tuned_scenarios(study_dir):
    trials = _rows(study_dir / "tune" / "trials.csv")
    assert sorted({r["law"] for r in trials}) == sorted(PAPER_LAWS)
    assert all(sum(r["law"] == law for r in trials) == 2 for law in PAPER_LAWS)
    table = _rows(study_dir / "tune" / "tune.csv")
    assert {(r["law"], r["gains"]) for r in table} == {
        (law, g) for law in PAPER_LAWS for g in ("paper", "tuned")}
    for law in PAPER_LAWS:
        scn = load_checked(study_dir / "tune" / "tuned" / f"{law}.yaml")
        assert scn.controller.type == law
        best = min((r for r in trials if r["law"] == law), key=lambda r: float(r["cost"]))
        lam = [float(best["lambda_x"]), float(best["lambda_y"])]
        assert scn.controller.lam == pytest.approx(lam, rel=1e-5)  # the CSV keeps 6 digits


def test_the_battery_scorecard_covers_every_effect_at_its_levels_and_the_baseline(study_dir):
    rows = _rows(study_dir / "battery" / "scorecard.csv")
    for law in ("smc36", "afsmc80"):
        mine = [r for r in rows if r["law"] == law]
        assert sum(r["effect"] == "none" for r in mine) == 1
        for e in EFFECTS:
            assert sum(r["effect"] == e.name for r in mine) == min(2, len(e.levels))
    baseline = next(r for r in rows if r["effect"] == "none" and r["law"] == "afsmc80")
    assert baseline["status"] == "ok" and float(baseline["error"]) < 1e-3
    assert (study_dir / "battery" / "battery.png").stat().st_size > 10_000


def test_the_report_judges_every_claim_in_every_condition(study_dir):
    text = (study_dir / "report.md").read_text(encoding="utf-8")
    for claim in CLAIMS:
        assert claim.text in text
    assert "| control period | 0.5 ms |" in text and "| tuned gains |" in text
    assert "| battery | payload = 8.0 |" in text
    n_conditions = 2 + 2 + 1 + sum(min(2, len(e.levels)) for e in EFFECTS)
    lines = text.splitlines()
    assert sum(line.startswith(("| control period |", "| battery |", "| paper gains |",
                                "| tuned gains |")) for line in lines) == n_conditions
    for rel in ("dt/dt.png", "tune/tune.png", "battery/battery.png"):
        assert f"]({rel})" in text


@pytest.mark.parametrize("args", [["--workers", "-1"], ["--trials", "0"]])
def test_bad_study_options_are_one_line_and_exit_2(args, tmp_path, capsys):
    assert main(["study", "dt", "--quick", "--out", str(tmp_path), *args]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())
