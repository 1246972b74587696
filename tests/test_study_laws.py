"""``afsmc study --laws ... --scenario FILE``: a law of one's own (docs/examples/my_law.py) goes
through every study on Dask workers and is tabled against each paper law; a scenario file is
the base condition of every law; bad laws and scenarios are one line, exit 2, nothing written."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.scenario.runs import load_checked
from afsmc.study import suite
from afsmc.study.battery import EFFECTS, BatteryConfig
from afsmc.study.dt import DtConfig
from afsmc.study.shared import law_raw, paper_raw
from afsmc.study.tune import TuneConfig

EXAMPLE = Path(__file__).parents[1] / "docs" / "examples" / "my_law.py"
MINE = "my_law:AdaptiveGainSMC"
SMALL = {
    "QUICK_DT": DtConfig(periods=(1e-3, 5e-4), duration=0.4),
    "QUICK_TUNE": TuneConfig(trials=2, batch=2, train_arms=1, heldout_arms=1, duration=0.4),
    "QUICK_BATTERY": BatteryConfig(duration=0.4, levels="ends"),
}


@pytest.fixture(scope="module")
def law_dir(tmp_path_factory):
    """The example law importable here and on Dask workers (they inherit PYTHONPATH)."""
    d = tmp_path_factory.mktemp("mylaw")
    shutil.copy(EXAMPLE, d / "my_law.py")
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(d))
        mp.setenv("PYTHONPATH", os.pathsep.join([str(d), os.environ.get("PYTHONPATH", "")]))
        yield d


@pytest.fixture(scope="module")
def study_dir(law_dir):
    out = law_dir / "out"
    with pytest.MonkeyPatch.context() as mp:
        for name, cfg in SMALL.items():
            mp.setattr(suite, name, cfg)
        code = main(["study", "all", "--quick", "--laws", f"afsmc80,{MINE}", "--workers", "2",
                     "--quiet", "--out", str(out)])
    assert code == 0
    return out


def test_the_example_law_is_tabled_against_the_reference_in_every_condition(study_dir):
    text = (study_dir / "report.md").read_text(encoding="utf-8")
    n_conditions = 2 + 2 + 1 + sum(min(2, len(e.levels)) for e in EFFECTS)
    assert f"### {MINE} against afsmc80: beats afsmc80 in " in text
    assert f" of {n_conditions} conditions" in text
    table = text.split(f"### {MINE} against afsmc80", 1)[1].split("\n\n#", 1)[0]
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]
    assert len(rows) == n_conditions
    paper = next(r for r in rows if r.startswith("| paper gains |"))
    mine, ref = (float(v) for v in paper.split(" | ")[2].split(" / "))
    assert 0 < mine < 1e-3 and 0 < ref < 1e-3  # both track the held-out arm
    wins = int(text.split("beats afsmc80 in ", 1)[1].split(" ", 1)[0])
    assert wins == sum(r.rstrip(" |").endswith("yes") for r in rows)


def test_the_example_law_is_tuned_from_its_own_spec_and_its_tuned_file_runs(study_dir):
    scn = load_checked(study_dir / "tune" / "tuned" / "my_law_AdaptiveGainSMC.yaml")
    assert scn.controller.type == MINE
    dt_rows = (study_dir / "dt" / "dt.csv").read_text().splitlines()
    assert sum(MINE in r and ",ok," in r for r in dt_rows) == 2  # ran on the workers


def test_the_header_states_the_sizes_in_words(study_dir):
    head = (study_dir / "report.md").read_text(encoding="utf-8").split("## Verdicts")[0]
    assert "Config(" not in head
    assert "2 control periods from 1 ms to 0.5 ms" in head
    assert "2 Optuna trials per law" in head and "1 held-out arms" in head
    assert f"laws: afsmc80, {MINE}" in head


def test_a_scenario_file_is_the_base_condition_of_every_law(tmp_path, law_dir):
    base = tmp_path / "base.yaml"
    base.write_text("name: base\ntrajectory: {type: circle, centre: [1.1, 0.4], radius: 0.1}\n"
                    f"controller: {{type: '{MINE}', gamma: [900.0, 900.0]}}\n")
    smc = law_raw("smc36", str(base))
    assert smc["trajectory"]["radius"] == 0.1
    assert smc["controller"] == paper_raw("smc36")["controller"]  # a paper law: its gains
    assert law_raw(MINE, str(base))["controller"]["gamma"] == [900.0, 900.0]
    assert law_raw(MINE)["controller"] == {"type": MINE}  # no file: the Spec's defaults
    assert law_raw(MINE)["trajectory"] == paper_raw("afsmc80")["trajectory"]


@pytest.mark.parametrize(("args", "why"), [
    (["--laws", "nosuch"], "unknown type 'nosuch'"),
    (["--laws", "my_law:Nope"], "cannot import 'my_law:Nope'"),
    (["--laws", ","], "name at least one law"),
    (["--scenario", "nosuch.yaml"], "no such file"),
    (["--scenario", "robustness"], "looks like a sweep file"),
    (["--scenario", "BAD"], "durration: unknown key"),
    (["--scenario", "FAR"], "leaves the workspace"),
])
def test_bad_laws_and_scenarios_are_one_line_exit_2_and_nothing_written(args, why, tmp_path,
                                                                        capsys, law_dir):
    files = {"BAD": "name: bad\ndurration: 1\n",
             "FAR": "name: far\ntrajectory: {type: circle, centre: [3.0, 0.0], radius: 0.1}\n"}
    if args[1] in files:
        (tmp_path / "in.yaml").write_text(files[args[1]])
        args = [args[0], str(tmp_path / "in.yaml")]
    out = tmp_path / "out"
    assert main(["study", "all", "--quick", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and args[0] in err[0] and why in err[0], err
    assert not out.exists()
