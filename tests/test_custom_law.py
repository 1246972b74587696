"""A law of one's own (docs/examples/my_law.py) runs, logs, validates, sweeps and compares like a
built-in one, named in a scenario by import path or by an entry point."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from afsmc import log
from afsmc.control.registry import REGISTRY, UnknownLaw, resolve_law
from afsmc.scenario.shipped import scenario_path

ROOT = Path(__file__).parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "my_law.py"
SCENARIO = """\
name: mine
duration: 1.0
controller: {type: "my_law:AdaptiveGainSMC", gamma: [800.0, 800.0]}
"""


@pytest.fixture
def law_dir(tmp_path, monkeypatch):
    shutil.copy(EXAMPLE, tmp_path / "my_law.py")
    (tmp_path / "mine.yaml").write_text(SCENARIO)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def _afsmc(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    # the law's folder, then the afsmc under test (not whichever one is installed)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(cwd), str(ROOT)]))
    return subprocess.run([sys.executable, "-m", "afsmc.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_the_example_law_runs_logs_validates_and_compares_from_a_scenario_file(law_dir):
    run = _afsmc(["run", "mine.yaml", "--out", "mine.mcap", "--quiet"], law_dir)
    assert run.returncode == 0, run.stderr
    data = log.read(law_dir / "mine.mcap")
    assert data.result.controller == "adaptive_gain_smc"
    assert data.result.state_labels == ("k_x", "k_y")
    k = data.result.state
    assert np.all(np.diff(k, axis=0) >= 0) and k[-1, 0] > k[0, 0]  # dk/dt = gamma |s| >= 0
    assert np.abs(data.result.e[len(k) // 2:]).max() < 1e-3
    validate = _afsmc(["validate", "--allow-import", "my_law", "mine.mcap"], law_dir)
    assert validate.returncode == 0, validate.stdout + validate.stderr
    builtin = _afsmc(["run", str(scenario_path("paper/step3_2_afsmc80.yaml")), "--set",
                      "duration=1", "--out", "afsmc80.mcap", "--quiet"], law_dir)
    assert builtin.returncode == 0, builtin.stderr
    compare = _afsmc(["compare", "mine.mcap", "afsmc80.mcap"], law_dir)
    assert compare.returncode == 0, compare.stderr
    assert "adaptive_gain_smc" in compare.stdout


def test_the_example_law_sweeps_on_dask_workers(law_dir):
    (law_dir / "sweep.yaml").write_text(
        "name: mysweep\nbase: mine.yaml\ngrid:\n  controller.gamma: [[100.0, 100.0], "
        "[2000.0, 2000.0]]\n")
    sweep = _afsmc(["sweep", "sweep.yaml", "--workers", "1", "--out", "out", "--quiet"], law_dir)
    assert sweep.returncode == 0, sweep.stderr
    rows = (law_dir / "out" / "results.csv").read_text().splitlines()
    assert len(rows) == 3 and all(",ok," in r for r in rows[1:]), rows


def test_a_laws_parameters_are_checked_by_its_own_spec_and_named_in_the_error(law_dir):
    run = _afsmc(["run", "mine.yaml", "--set", "controller.gamma=[-1, 1]", "--out", "x.mcap"],
                 law_dir)
    assert run.returncode == 2
    assert "controller.gamma.0: must be > 0" in run.stderr and len(run.stderr.splitlines()) == 1
    assert not (law_dir / "x.mcap").exists()
    run = _afsmc(["run", "mine.yaml", "--set", "controller.gama=1", "--out", "x.mcap"], law_dir)
    assert run.returncode == 2
    assert "--set controller.gama=1: unknown key 'gama' (did you mean 'gamma'?)" in run.stderr


def test_an_import_path_that_does_not_import_is_one_line_naming_the_type(law_dir):
    run = _afsmc(["run", "mine.yaml", "--set", "controller.type=no_such_module:Law"], law_dir)
    assert run.returncode == 2 and len(run.stderr.splitlines()) == 1
    assert "controller: cannot import 'no_such_module:Law'" in run.stderr
    with pytest.raises(UnknownLaw, match="not a TaskSpaceController"):
        resolve_law("my_law:AdaptiveGainSMCSpec", imports=True)


def test_a_law_registered_by_an_installed_packages_entry_point_resolves_by_name(law_dir):
    dist = law_dir / "my_law-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: my-law\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[afsmc.controllers]\nadaptive_gain = my_law:AdaptiveGainSMC\n")
    assert resolve_law("adaptive_gain").name == "adaptive_gain_smc"
    run = _afsmc(["run", "mine.yaml", "--set", "controller.type=adaptive_gain", "--out",
                  "ep.mcap", "--quiet"], law_dir)
    assert run.returncode == 0, run.stderr


def test_every_builtin_law_declares_each_parameter_with_a_unit_and_a_default():
    for name, law in REGISTRY.items():
        fields = law.Spec.model_fields
        assert "lam" in fields and "feedback" in fields, name
        for key, field in fields.items():
            if key in ("type", "feedback", "rules", "gamma_mode", "nullspace", "regularisation"):
                continue
            extra = field.json_schema_extra or {}
            assert isinstance(extra, dict) and extra.get("unit"), (name, key)
            if "tune" in extra:
                low, high = extra["tune"]
                assert 0 < low < high, (name, key)


def test_a_renamed_law_is_still_accepted_under_its_old_name():
    from afsmc.control.registry import ALIASES

    assert ALIASES["smc"] == "smc36" and resolve_law("smc") is REGISTRY["smc36"]
    from afsmc.scenario.files import scenario_from_dict

    scn = scenario_from_dict({"name": "old", "controller": {"type": "smc", "K": [100, 90]}})
    assert scn.controller.type == "smc" and scn.controller.K == [100.0, 90.0]


def test_afsmc_laws_lists_each_parameter_from_the_laws_own_declaration(law_dir, capsys):
    from afsmc.cli import main

    assert main(["laws", "afsmc80", "my_law:AdaptiveGainSMC"]) == 0
    out = capsys.readouterr().out
    assert "Gamma" in out and "robust gain of eq. (80)" in out and "0.1 .. 100" in out
    assert "gain adaptation rate" in out and "N s/m" in out
    assert main(["laws"]) == 0
    out = capsys.readouterr().out
    assert all(f"{name} (" in out for name in REGISTRY)
    assert main(["laws", "pid"]) == 2
