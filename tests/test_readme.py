"""The README's usage block works as written, pasted in order into an empty folder.

Each line of the first ``bash`` block under "## Using it" is run through ``afsmc.cli.main`` (the
``afsmc`` console script's entry point) in a fresh temporary folder, so every file a command
reads must come from the shipped package or from an earlier line. Two lines take minutes and are
run in a shorter form, which only changes how much work they do, never what they read or write:
- ``afsmc sweep robustness``: the shipped sweep file with ``samples: 1`` and runs of 0.2 s
  (5 runs instead of 200 of 5 s), written beside the test and named as a path;
- ``afsmc bench``: with ``--quick --ivp-budget 1`` (short runs: a smoke test, not numbers).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import yaml

from afsmc.cli import main
from afsmc.scenario.shipped import resolve

README = Path(__file__).resolve().parents[1] / "README.md"


def usage_block() -> list[list[str]]:
    """The commands of the README's usage block, as argv lists without the ``afsmc``."""
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Using it"):]
    block = re.search(r"```bash\n(.*?)```", section, re.S)
    assert block is not None, "no bash block under '## Using it'"
    commands = [shlex.split(line, comments=True) for line in block.group(1).splitlines()]
    commands = [c for c in commands if c]
    assert all(c[0] == "afsmc" for c in commands), commands
    return [c[1:] for c in commands]


def _shorter(argv: list[str], folder: Path) -> list[str]:
    """The documented shorter form of a long-running command (see the module docstring)."""
    if argv[0] == "sweep":
        spec = yaml.safe_load(resolve(argv[1], kind="sweep").read_text(encoding="utf-8"))
        spec.update(samples=1, base="paper/step3_2_afsmc80.yaml",
                    set={**spec.get("set", {}), "duration": 0.2})
        small = folder.parent / f"{folder.name}_sweep.yaml"
        small.write_text(yaml.safe_dump(spec), encoding="utf-8")
        return ["sweep", str(small), *argv[2:]]
    if argv[0] == "bench":
        return [*argv, "--quick", "--ivp-budget", "1"]
    return argv


def test_the_usage_block_names_the_logs_that_compare_and_validate_read():
    commands = usage_block()
    verbs = [c[0] for c in commands]
    assert {"run", "compare", "validate", "sweep", "bench", "check-model"} <= set(verbs)
    written = {"logs/step3_2_afsmc80.mcap", "logs/step1_smc.mcap", "logs/m2.mcap"}
    for argv in commands:
        if argv[0] in ("compare", "validate"):
            assert {a for a in argv if a.endswith(".mcap")} <= written, argv


def test_every_command_of_the_usage_block_succeeds_in_order_in_an_empty_folder(
        tmp_path, monkeypatch, capsys):
    folder = tmp_path / "fresh"
    folder.mkdir()
    monkeypatch.chdir(folder)
    for argv in usage_block():
        if argv == ["--help"]:
            try:
                main(argv)
            except SystemExit as stop:
                assert stop.code == 0
            continue
        code = main(_shorter(argv, folder))
        captured = capsys.readouterr()
        assert code == 0, f"afsmc {' '.join(argv)} -> exit {code}: {captured.err.strip()}"
    assert (folder / "logs" / "step1_smc.mcap").is_file()
    assert (folder / "reports" / "cmp" / "torques.png").is_file()
    assert (folder / "reports" / "bench.json").is_file()
    assert (folder / "reports" / "sweeps" / "robustness" / "results.csv").is_file()
