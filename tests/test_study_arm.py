"""``afsmc study ... --arm NAME``: the studies on an arm from an MJCF (tiny sizes on the planar
three-link arm, the cheapest), each law on the arm's shipped scenario, the battery's effects
that mean something there, and the paper's claims judged on that arm's runs."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.scenario.files import apply_overrides, read_yaml, scenario_from_dict
from afsmc.scenario.runs import load_checked
from afsmc.scenario.shipped import ARM_SCENARIOS, scenario_path
from afsmc.study import suite
from afsmc.study.battery import EFFECTS, BatteryConfig, effects_on
from afsmc.study.dt import DtConfig
from afsmc.study.shared import PAPER_LAWS, StudyRunner, law_raw
from afsmc.study.tune import TuneConfig, draw_arms, run_tune, search_space
from afsmc.tables import fmt


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _study(out: Path, args: list[str], **configs) -> Path:
    with pytest.MonkeyPatch.context() as mp:
        for name, cfg in configs.items():
            mp.setattr(suite, name, cfg)
        assert main(["study", *args, "--arm", "three_link", "--quick", "--workers", "0",
                     "--quiet", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def dt_dir(tmp_path_factory) -> Path:
    return _study(tmp_path_factory.mktemp("arm_dt"), ["dt"],
                  QUICK_DT=DtConfig(periods=(2e-3, 1e-3), duration=0.1))


@pytest.fixture(scope="module")
def battery_dir(tmp_path_factory) -> Path:
    return _study(tmp_path_factory.mktemp("arm_battery"), ["battery", "--laws", "afsmc80"],
                  QUICK_BATTERY=BatteryConfig(duration=0.1, levels="ends"))


def test_each_shipped_arm_names_its_scenario_and_that_scenario_drives_it():
    for arm, relative in ARM_SCENARIOS.items():
        assert read_yaml(scenario_path(relative))["plant"]["arm"] == arm


def test_on_an_arm_a_law_not_the_files_gets_its_arm_defaults_and_late_events_are_left_out():
    ur5e = str(scenario_path(ARM_SCENARIOS["ur5e"]))
    own, other = law_raw("afsmc80", ur5e), law_raw("smc36", ur5e, duration=2.5)
    assert own["controller"] == read_yaml(ur5e)["controller"]  # the file's law: its gains
    assert set(other["controller"]) == {"type", "lambda", "nullspace"}  # no afsmc80 gains
    assert [ev["t"] for ev in other["plant"]["events"]] == [2.0]  # the release at 3 s: gone
    scenario_from_dict(other)  # valid: no event after the run's end


def test_the_dt_study_on_an_arm_runs_every_paper_law_on_it_and_judges_the_claims_there(dt_dir):
    rows = _rows(dt_dir / "dt" / "dt.csv")
    assert {(r["law"], float(r["control_period"])) for r in rows} == {
        (law, p) for law in PAPER_LAWS for p in (2e-3, 1e-3)}
    assert all(r["status"] == "ok" for r in rows)
    smc = {float(r["control_period"]): r for r in rows if r["law"] == "smc36"}
    error = {p: max(float(r["max_abs_e_x"]), float(r["max_abs_e_y"])) for p, r in smc.items()}
    assert error[1e-3] < error[2e-3]
    text = (dt_dir / "report.md").read_text(encoding="utf-8")
    assert text.startswith("# Do the paper's claims hold on three_link?")
    assert "judged on the laws' numbers on three_link" in text
    assert "`afsmc study dt --quick --arm three_link`" in text
    assert "reaches the paper at" not in text  # the paper's errors are its arm's
    assert f"| smc36 | {fmt(error[2e-3])} | {fmt(error[1e-3])} |" in text
    periods = [line for line in text.splitlines() if line.startswith("| control period |")]
    assert len(periods) == 2 and not any("n/a" in line for line in periods)


def test_the_battery_on_an_arm_runs_every_effect_it_has_and_says_which_it_skips(battery_dir):
    rows = _rows(battery_dir / "battery" / "scorecard.csv")
    on_arm = {e.name for e in effects_on("three_link")}
    assert on_arm == {e.name for e in EFFECTS} - {"links"}  # every effect but point masses
    assert {r["effect"] for r in rows} == on_arm | {"none"}
    by = {(r["effect"], r["severity"]): r for r in rows}
    assert all(by[(e, "1")]["status"] == "ok" for e in on_arm)  # the mildest level of each
    base = by[("none", "0")]
    assert float(by[("joint_damping", "2")]["error"]) > 2 * float(base["error"])  # 100 N m s
    late = by[("control_delay", "2")]  # 16 periods: 8 ms late on a 0.5 ms loop
    assert late["status"] == "failed" or float(late["error"]) > 10 * float(base["error"])
    assert float(by[("torque_limit", "2")]["error"]) > 2 * float(base["error"])  # 50 N m
    assert float(by[("payload", "2")]["error"]) > 2 * float(base["error"])  # 8 kg
    assert float(by[("sensor_noise", "2")]["chattering"]) > 10 * float(base["chattering"])
    text = (battery_dir / "report.md").read_text(encoding="utf-8")
    assert "| battery | none (three_link's scenario) |" in text
    assert "Not run on three_link" in text
    skipped = text.split("Not run on three_link", 1)[1]
    for e in EFFECTS:
        if e.name not in on_arm:
            assert f"| {e.name} | " in skipped and f" | {e.not_on_arm} |" in skipped
    assert "9 effects of the 10" in text


def test_tuning_on_an_arm_searches_its_arm_spec_on_drawn_variants_and_writes_runnable_files(
        tmp_path):
    three_link = str(scenario_path(ARM_SCENARIOS["three_link"]))
    arms = draw_arms(3, 0, arm=True)
    assert set(arms[0]) == {"nominal.mass_scale", "nominal.inertia_scale",
                            "nominal.length_scale", "plant.payload.mass"}
    for relative in ARM_SCENARIOS.values():  # the draws mean the same on every shipped arm
        scenario_from_dict(apply_overrides(read_yaml(scenario_path(relative)),
                                           list(arms[0].items())))
    cfg = TuneConfig(trials=1, batch=1, train_arms=1, heldout_arms=1, duration=0.1,
                     laws=("afsmc80",), scenario=three_link)
    with StudyRunner(workers=0, quiet=True) as runner:
        study = run_tune(runner, tmp_path, cfg)
    assert study.arm == "three_link"
    assert {r["gains"] for r in study.rows} == {"default", "tuned"}
    knobs = [n for k in search_space("afsmc80", arm=True) for n in k.names]
    assert "lambda" in knobs and "lambda_x" not in knobs  # one number for every task axis
    assert list(_rows(tmp_path / "trials.csv")[0])[3:] == knobs
    scn = load_checked(tmp_path / "tuned" / "afsmc80.yaml")
    assert scn.plant.arm == "three_link"
    assert scn.controller.lam == pytest.approx(study.best["afsmc80"]["lambda"])


@pytest.mark.parametrize(("args", "why"), [
    (["dt", "--arm", "nosuch"], "--arm nosuch: not a shipped arm"),
    (["dt", "--arm", "two_link_elbow"], "leave --arm out"),
    (["dt", "--arm", "step1_smc"], "not a scenario of an arm from an MJCF"),
    (["dt", "--arm", "robustness"], "looks like a sweep file"),
    (["dt", "--arm", "three_link", "--scenario", "step1_smc"], "not both"),
    (["match", "--arm", "three_link"], "--arm: study match reproduces the paper's table"),
    (["dt", "--arm", "three_link", "--laws", "paper_only:NotALaw"],
     "is not a TaskSpaceController subclass"),
])
def test_bad_arm_studies_are_one_line_exit_2_and_nothing_written(args, why, tmp_path, capsys,
                                                                 monkeypatch):
    (tmp_path / "paper_only.py").write_text(
        "class NotALaw:\n    name = 'not_a_law'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    assert main(["study", *args, "--quick", "--workers", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and why in err[0], err
    assert not out.exists()
