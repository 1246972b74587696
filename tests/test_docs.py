"""The documentation works as written and cannot drift from the code.

- Every shell and Python block of the README and of the docs pages runs, page by page in order
  in an empty folder, unless the line above it says ``<!-- not run here: why -->`` (the
  README's usage block is run by tests/test_readme.py). A shell line is an ``afsmc`` command
  (run through ``afsmc.cli.main``) or a ``python`` one; two long commands run in the shorter
  form of tests/test_readme.py (a sweep of one sample of 0.2 s runs, ``bench --quick``),
  which changes how much work they do, never what they read or write.
- Every field of the scenario schema and of every law's Spec states its unit and meaning, and
  the generated reference pages show each one with the defaults a run would use.
- The README is short and starts with its two Quickstart commands; no page tells the history
  of the work; the performance page states where its figures come from.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from pydantic import BaseModel

from afsmc.bench.page import MEASURE_COMMAND, performance_figures
from afsmc.cli import main
from afsmc.control.registry import REGISTRY
from afsmc.control.spec import Strict, describe, param
from afsmc.scenario.schema import validate_scenario
from afsmc.scenario.shipped import resolve
from afsmc.view import reference

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md"))
README = ROOT / "README.md"
NOT_RUN = re.compile(r"<!-- not run here: (.+?) -->")
RUN_LANGUAGES = {"bash", "sh", "shell", "console", "python", "py"}
#: words that tell the history of the work rather than what the tool does
HISTORY = ("measured today", "this round", "a third today", "base commit", "earlier round",
           "used to be", "no longer", "for now", "this session")


def blocks(path: Path) -> list[tuple[str, str, str | None]]:
    """The fenced blocks of a page: (language, text, why it is not run or None)."""
    out: list[tuple[str, str, str | None]] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        fence = re.match(r"^```(\w*)", lines[i])
        if not fence:
            i += 1
            continue
        before = next((line for line in reversed(lines[:i]) if line.strip()), "")
        marker = NOT_RUN.fullmatch(before.strip())
        end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith("```"))
        out.append((fence.group(1), "\n".join(lines[i + 1:end]) + "\n",
                    marker.group(1) if marker else None))
        i = end + 1
    return out


def _shorter(argv: list[str], folder: Path) -> list[str]:
    """The shorter form of a long command (see the module docstring)."""
    if argv[0] == "sweep":
        source = resolve(argv[1], kind="sweep")
        spec = yaml.safe_load(source.read_text(encoding="utf-8"))
        spec.update(samples=1, base=str((source.parent / spec["base"]).resolve()),
                    set={**spec.get("set", {}), "duration": 0.2})
        small = folder.parent / f"{folder.name}_{source.stem}.yaml"
        small.write_text(yaml.safe_dump(spec), encoding="utf-8")
        return ["sweep", str(small), *argv[2:]]
    if argv[0] == "bench":
        return [*argv, "--quick", "--ivp-budget", "1"]
    return argv


def _run_shell(text: str, where: str, folder: Path, capsys) -> None:
    for line in text.replace("\\\n", " ").splitlines():
        for command in line.split(" && "):
            argv = shlex.split(command, comments=True)
            if not argv:
                continue
            if argv[0] == "afsmc":
                code = main(_shorter(argv[1:], folder))
                err = capsys.readouterr().err.strip()
                assert code == 0, f"{where}: {command} -> exit {code}: {err}"
            elif argv[0] in ("python", "python3"):
                done = subprocess.run([sys.executable, *argv[1:]], cwd=folder,
                                      capture_output=True, text=True, timeout=600,
                                      env={**os.environ, "PYTHONPATH": str(ROOT)})
                assert done.returncode == 0, f"{where}: {command}: {done.stderr[-2000:]}"
            else:
                pytest.fail(f"{where}: {command!r} is neither an afsmc nor a python command: "
                            "mark its block <!-- not run here: why -->")


@pytest.mark.parametrize("page", [README, *PAGES], ids=lambda p: p.name)
def test_every_shell_and_python_block_runs_or_says_why_not(page, tmp_path, monkeypatch,
                                                          capsys):
    folder = tmp_path / "fresh"
    folder.mkdir()
    monkeypatch.chdir(folder)
    for k, (language, text, why) in enumerate(blocks(page)):
        where = f"{page.name}, block {k + 1}"
        if language not in RUN_LANGUAGES:
            continue
        if why is not None:
            assert why.strip(), f"{where}: say why the block is not run"
            continue
        if language in ("python", "py"):
            exec(compile(text, where, "exec"), {"__name__": "__main__"})
        else:
            _run_shell(text, where, folder, capsys)


def test_a_block_marked_not_run_is_told_from_one_that_runs(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("text\n\n<!-- not run here: it serves forever -->\n```bash\nafsmc run x "
                    "--live\n```\n\n```bash\nafsmc scenarios\n```\n\n```yaml\na: 1\n```\n")
    assert blocks(page) == [("bash", "afsmc run x --live\n", "it serves forever"),
                            ("bash", "afsmc scenarios\n", None), ("yaml", "a: 1\n", None)]


# -- generated reference pages ---------------------------------------------------------------

def test_every_field_of_the_schema_and_of_every_law_spec_states_its_unit_and_meaning():
    missing = reference.undocumented()
    assert missing == [], ("fields without param(default, unit, meaning): "
                           + ", ".join(missing))


def test_a_field_without_a_meaning_or_a_unit_is_reported():
    class Mine(Strict):
        documented: float = param(1.0, "m", "a length")
        bare: float = 2.0
        unitless: float = param(1.0, "", "a pure number")

    class MineSpec(BaseModel):
        described_only: int = 3

    MineSpec.model_fields["described_only"].description = "a count"
    found = reference.undocumented([Mine, MineSpec])
    assert [f.rsplit(".", 1)[1] for f in found] == ["bare", "described_only"]


def _section(text: str, path: str) -> str:
    start = text.index(f"### `{path}`\n")
    end = text.find("\n### ", start + 1)
    return text[start:end if end > 0 else None]


def test_the_scenario_reference_shows_every_key_with_the_defaults_a_run_uses():
    text = reference.scenario_reference()
    for section in reference._sections(reference.Scenario, "", ()):
        part = _section(text, section.path)
        for name, field in section.model.model_fields.items():
            assert f"| `{field.alias or name}` |" in part, (section.path, name)
    top = _section(text, "top level")
    for column, arm in enumerate(["two_link_elbow", "puma560"]):
        scn = validate_scenario({"name": "x", "controller": {"type": "afsmc80"},
                                 "plant": {"arm": arm}})
        for key in ("duration", "dt", "seed", "max_error"):
            row = next(r for r in top.splitlines() if r.startswith(f"| `{key}` |"))
            assert json.loads(row.split(" | ")[3 + column]) == getattr(scn, key), (arm, key)
    plant = _section(text, "plant")
    l1 = next(r for r in plant.splitlines() if r.startswith("| `L1` |")).split(" | ")
    assert json.loads(l1[3]) == validate_scenario(
        {"name": "x", "controller": {"type": "smc36"}}).plant.L1
    assert l1[4] == "null"  # another arm refuses the paper arm's own keys


def test_the_law_reference_shows_every_law_with_its_equation_and_every_parameter():
    text = reference.law_reference()
    for name, law in REGISTRY.items():
        start = text.index(f"## `{name}`")
        part = text[start:text.find("\n## ", start + 1)]
        assert law.__doc__.strip().splitlines()[0] in part
        own = [r["name"] for r in describe(law.Spec)
               if r["name"] not in ("lambda", "feedback", "nullspace", "regularisation")]
        for param_name in own:
            assert f"| `{param_name}` |" in part, (name, param_name)


# -- README, history, performance ---------------------------------------------------------------

def test_the_readme_is_short_and_starts_with_the_two_quickstart_commands():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 200
    headings = re.findall(r"^## (.+)$", text, re.M)
    assert headings[0] == "Quickstart"
    language, quickstart, _ = blocks(README)[0]
    commands = [line for line in quickstart.splitlines() if line.strip()]
    assert language == "bash" and len(commands) == 2
    assert "afsmc reproduce" in commands[0] and "pytest" in commands[1]
    assert commands[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "docs/arm.gif" in text


def test_every_link_of_the_readme_into_the_docs_exists():
    links = re.findall(r"\]\((docs/[^)#]+)", README.read_text(encoding="utf-8"))
    assert links
    for link in links:
        assert (ROOT / link).is_file(), link


@pytest.mark.parametrize("page", [README, *PAGES, ROOT / "bench" / "README.md"],
                         ids=lambda p: p.name)
def test_no_page_tells_the_history_of_the_work(page):
    text = page.read_text(encoding="utf-8").lower()
    assert not [h for h in HISTORY if h in text]


def test_the_performance_page_says_what_to_run_when_nothing_was_measured(tmp_path):
    text = performance_figures(tmp_path / "none.json")
    assert "Not measured" in text and MEASURE_COMMAND in text


def test_the_performance_page_states_when_where_and_with_what_it_was_measured(tmp_path):
    res = json.loads((ROOT / "docs" / "data" / "bench.json").read_text(encoding="utf-8"))
    res["machine"].update(date="2031-02-03 04:05 UTC", cpu="Some CPU 9000", cores=7,
                          mujoco="9.9.9", numba="8.8.8")
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(res), encoding="utf-8")
    text = performance_figures(path)
    for stated in ("2031-02-03 04:05 UTC", "Some CPU 9000", "7 cores", "MuJoCo 9.9.9",
                   "numba 8.8.8"):
        assert stated in text
    assert f"{res['closed_loop_step_us']['afsmc80']:.2f}" in text
