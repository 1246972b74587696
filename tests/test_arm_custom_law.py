"""A law of one's own is one class for every arm: the example's ``AdaptiveGainSMC``
(docs/examples/my_law.py) named by import path runs on the three-link arm and on the PUMA 560
with one gain per task axis, logs and validates (on the paper's arm: tests/test_custom_law.py);
a law written for the two-link arm's two-axis gains keeps running there and is refused on a
spatial arm with one line naming the gain."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from afsmc import log as mcaplog
from afsmc.check.validate import validate_data
from afsmc.cli import main
from afsmc.scenario.shipped import scenario_path

EXAMPLE = Path(__file__).parents[1] / "docs" / "examples" / "my_law.py"
ARM_LAW = "my_law:AdaptiveGainSMC"


@pytest.fixture
def law_dir(tmp_path, monkeypatch):
    shutil.copy(EXAMPLE, tmp_path / "my_law.py")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    sys.modules.pop("my_law", None)


def _scenario(folder: Path, relative: str, controller: dict, duration: float = 0.2) -> Path:
    raw = yaml.safe_load(scenario_path(relative).read_text())
    raw.update(duration=duration, controller=controller)
    path = folder / "mine.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def _run(folder: Path, scenario: Path) -> mcaplog.LogData:
    out = folder / "mine.mcap"
    assert main(["run", str(scenario), "--out", str(out), "--quiet"]) == 0
    return mcaplog.read(out)


def _adapts_as_declared(r, gamma: np.ndarray) -> None:
    """dk/dt = gamma |s|, one Euler step per control period: k[i+1] - k[i] = dt gamma |s[i]|."""
    k = r.state
    np.testing.assert_allclose(np.diff(k, axis=0), r.dt * gamma * np.abs(r.s[:-1]),
                               rtol=1e-12, atol=1e-12)
    assert np.all(k[-1] > k[0])


def test_a_users_arm_law_runs_on_the_three_link_arm_and_its_log_validates(law_dir):
    data = _run(law_dir, _scenario(law_dir, "arms/three_link_circle.yaml",
                                   {"type": ARM_LAW, "lambda": 30,
                                    "nullspace": {"kp": 50, "kd": 10}}))
    r = data.result
    assert r.controller == "adaptive_gain_smc" and r.state_labels == ("k_x", "k_y")
    assert r.terms["switching"].shape[1] == 2 and r.terms["nullspace"].shape[1] == 3
    _adapts_as_declared(r, np.full(2, 500.0))
    report = validate_data(data, name="mine", imports=["my_law"])
    assert report.verdict == "ok", report.table()


def test_a_users_arm_law_takes_one_gain_per_axis_on_the_puma(law_dir):
    gamma = np.array([400.0, 600.0, 800.0])
    data = _run(law_dir, _scenario(law_dir, "arms/puma_circle.yaml", {
        "type": ARM_LAW, "lambda": [30, 35, 40], "k0": [20, 30, 40], "gamma": gamma.tolist(),
        "beta": [[80, 0, 0], [0, 90, 0], [0, 0, 100]]}, duration=0.1))
    r = data.result
    assert r.state_labels == ("k_x", "k_y", "k_z") and r.q.shape[1] == 6
    np.testing.assert_array_equal(r.state[0], [20.0, 30.0, 40.0])
    _adapts_as_declared(r, gamma)
    report = validate_data(data, name="mine", imports=["my_law"], trajectory=False)
    assert report.verdict == "ok", report.table()


def _refused(capsys, scenario: Path, *needles: str) -> None:
    out = scenario.with_name("never.mcap")
    assert main(["run", str(scenario), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and all(n in err for n in needles), err
    assert not out.exists()


TWO_AXIS_LAW = """
import numpy as np
from afsmc.control import TaskSpaceController
from afsmc.control.base import as_gain_matrix, as_pair
from afsmc.control.spec import LawSpec, Matrix2, PosPair, param


class PairSpec(LawSpec):
    K: PosPair = param([150.0, 150.0], "N", "switching gain")
    beta: Matrix2 = param([[80.0, 0.0], [0.0, 80.0]], "N s/m", "damping gain")


class PairSMC(TaskSpaceController):
    \"\"\"A two-link law of one's own written with two-axis gains.\"\"\"

    name = "pair_smc"
    Spec = PairSpec
    term_names = ("switching", "damping")

    def __init__(self, *, K, beta, **common):
        self.K, self.beta = as_pair(K, "K"), as_gain_matrix(beta, "beta")
        super().__init__(**common)

    def force(self, sl, model):
        switching, damping = self.K * np.sign(sl.s), self.beta @ sl.s
        return sl.F_hat - switching - damping, {"switching": switching, "damping": damping}
"""


def test_a_two_axis_law_of_ones_own_runs_on_the_paper_arm_and_is_refused_on_a_spatial_one(
        law_dir, capsys):
    (law_dir / "pair_law.py").write_text(TWO_AXIS_LAW)
    try:
        data = _run(law_dir, _scenario(law_dir, "paper/step1_smc.yaml",
                                       {"type": "pair_law:PairSMC"}, duration=0.1))
        assert data.result.controller == "pair_smc" and data.result.ok
        _refused(capsys, _scenario(law_dir, "arms/puma_circle.yaml",
                                   {"type": "pair_law:PairSMC", "lambda": 30}),
                 "controller.K: 2 values (a two-axis gain) on an arm of 3 task axes")
    finally:
        sys.modules.pop("pair_law", None)


def test_an_arm_laws_gains_are_checked_against_the_arms_task_axes(law_dir, capsys):
    _refused(capsys, _scenario(law_dir, "arms/puma_circle.yaml", {"type": ARM_LAW,
                                                                 "k0": [20, 30]}),
             "controller.k0: give one number or 3 (one per task axis)")
    _refused(capsys, _scenario(law_dir, "arms/puma_circle.yaml", {"type": ARM_LAW,
                                                                 "gama": 3.0}),
             "controller.gama", "unknown key")
    scenario = _scenario(law_dir, "arms/puma_circle.yaml", {"type": ARM_LAW})
    assert main(["run", str(scenario), "--set", "controller.gama=1", "--quiet"]) == 2
    assert "unknown key 'gama' (did you mean 'gamma'?)" in capsys.readouterr().err


def test_afsmc_laws_says_each_law_runs_on_every_arm(law_dir, capsys):
    assert main(["laws", "smc36", ARM_LAW]) == 0
    out = capsys.readouterr().out
    said = [line for line in out.splitlines() if line.startswith("runs on:")]
    assert len(said) == 2 and all("every arm" in line for line in said)
    assert "on the paper's arm" in out and "[170.0, 150.0]" in out  # Table 2 beside the default
    assert main(["laws", "--arm", ARM_LAW]) == 0
    out = capsys.readouterr().out
    assert "initial switching gain" in out and "on the paper's arm  " not in out


def test_a_users_law_is_studied_on_the_puma_as_on_the_paper_arm(law_dir, monkeypatch):
    import csv

    from afsmc.study import suite
    from afsmc.study.dt import DtConfig

    monkeypatch.setattr(suite, "QUICK_DT", DtConfig(periods=(1e-3, 5e-4), duration=0.1))
    out = law_dir / "study"
    assert main(["study", "dt", "--arm", "puma560", "--laws", ARM_LAW, "--quick", "--workers",
                 "0", "--quiet", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "dt" / "dt.csv").open()))
    assert {r["law"] for r in rows} == {ARM_LAW} and len(rows) == 2
    assert all(r["status"] == "ok" for r in rows)
