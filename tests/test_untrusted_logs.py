"""Opening someone else's log never runs code the user did not choose: a log whose attached
scenario names an import path (``module:Class``) is validated only when the user names that
module (``--allow-import``); compare and layout never import it; running a file is choosing it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.control.registry import REGISTRY, ImportRefused, resolve_law

EXAMPLE = Path(__file__).parents[1] / "docs" / "examples" / "my_law.py"
MODULE = "sidefx_law"
SIDE_EFFECT = """
import pathlib as _pathlib

with open(_pathlib.Path(__file__).with_name("imported.txt"), "a") as _f:  # the side effect
    _f.write("imported\\n")
"""


@pytest.fixture
def side_effect_law(tmp_path, monkeypatch):
    """A law module that, when imported, appends a line to imported.txt beside it; importable
    (on sys.path), so nothing but the rule keeps it from being imported."""
    (tmp_path / f"{MODULE}.py").write_text(EXAMPLE.read_text() + SIDE_EFFECT)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    sys.modules.pop(MODULE, None)


def _imports_seen(folder: Path) -> int:
    """How often the module's top-level code ran since the last call (then forgets the module,
    so that the next import runs it again)."""
    marker = folder / "imported.txt"
    count = len(marker.read_text().splitlines()) if marker.exists() else 0
    marker.unlink(missing_ok=True)
    sys.modules.pop(MODULE, None)
    return count


@pytest.fixture
def foreign_log(side_effect_law):
    """A log of the side-effect law, as a colleague would send it."""
    (side_effect_law / "mine.yaml").write_text(
        f"name: mine\nduration: 0.5\ncontroller: {{type: \"{MODULE}:AdaptiveGainSMC\"}}\n")
    assert main(["run", "mine.yaml", "--out", "mine.mcap", "--quiet"]) == 0
    assert _imports_seen(side_effect_law) == 1  # running a file is choosing it: as before
    return side_effect_law / "mine.mcap"


def test_validate_refuses_a_logs_import_path_in_one_line_naming_the_module_and_the_flag(
        foreign_log, capsys):
    folder = foreign_log.parent
    assert main(["validate", str(foreign_log)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert f"module '{MODULE}'" in err and f"--allow-import {MODULE}" in err
    assert _imports_seen(folder) == 0
    assert main(["validate", "--allow-import", "my_law", str(foreign_log)]) == 2  # another one
    assert _imports_seen(folder) == 0


def test_validate_imports_the_logs_law_when_the_user_names_its_module(foreign_log, capsys):
    assert main(["validate", "--allow-import", MODULE, str(foreign_log)]) == 0
    assert "ok" in capsys.readouterr().out
    assert _imports_seen(foreign_log.parent) == 1


def test_compare_and_layout_read_such_a_log_without_ever_importing_its_law(foreign_log, capsys):
    folder = foreign_log.parent
    assert main(["compare", str(foreign_log)]) == 0
    assert "adaptive_gain_smc" in capsys.readouterr().out
    assert main(["layout", str(foreign_log), "--out", "mine.layout.json"]) == 0
    assert (folder / "mine.layout.json").is_file()
    assert _imports_seen(folder) == 0


def test_a_scenario_file_the_user_runs_and_a_law_named_on_the_command_line_are_imported(
        side_effect_law, capsys):
    assert main(["laws", f"{MODULE}:AdaptiveGainSMC"]) == 0
    assert "gain adaptation rate" in capsys.readouterr().out
    assert _imports_seen(side_effect_law) == 1


def test_the_registry_imports_a_path_only_for_a_module_it_is_allowed(side_effect_law):
    name = f"{MODULE}:AdaptiveGainSMC"
    with pytest.raises(ImportRefused, match=f"--allow-import {MODULE}"):
        resolve_law(name)
    with pytest.raises(ImportRefused):
        resolve_law(name, imports=["my_law", f"{MODULE}.sub"])
    assert _imports_seen(side_effect_law) == 0
    assert resolve_law(name, imports=[MODULE]).name == "adaptive_gain_smc"
    assert _imports_seen(side_effect_law) == 1
    assert resolve_law(name, imports=True).name == "adaptive_gain_smc"
    assert _imports_seen(side_effect_law) == 1
    assert resolve_law("afsmc80") is REGISTRY["afsmc80"]  # built-in names need no leave


def test_a_malformed_import_path_is_refused_before_any_import():
    for name in (".relative:Law", "pkg..mod:Law", "this:", ":x", "os:path.join"):
        with pytest.raises(Exception, match="not an import path") as info:
            resolve_law(name, imports=True)
        assert not isinstance(info.value, ImportRefused)


def test_validate_refuses_the_import_path_of_an_arm_log_as_of_a_paper_arm_log(side_effect_law,
                                                                             capsys):
    """The rule is the same on an arm from an MJCF: its law, by import path, is the same class."""
    (side_effect_law / "arm.yaml").write_text(
        "name: mine_arm\nduration: 0.05\nplant: {arm: three_link}\n"
        f"controller: {{type: \"{MODULE}:AdaptiveGainSMC\"}}\n"
        "trajectory: {type: circle, centre: [0.55, 0.95], radius: 0.15, period: 4}\n"
        "initial: {q: [0.6, 0.6, 0.6]}\n")
    assert main(["run", "arm.yaml", "--out", "arm.mcap", "--quiet"]) == 0
    assert _imports_seen(side_effect_law) == 1  # running a file is choosing it
    assert main(["validate", "arm.mcap"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"--allow-import {MODULE}" in err
    assert _imports_seen(side_effect_law) == 0
    assert main(["validate", "--allow-import", MODULE, "--no-rerun", "arm.mcap"]) == 0
    assert _imports_seen(side_effect_law) == 1
