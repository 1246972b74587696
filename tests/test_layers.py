"""The package layout is the architecture: each sub-package is one layer, and data flows down.

A module may import its own layer and the layers below it, never one above; and no two modules
import each other (directly or through others).
"""

from __future__ import annotations

import ast
from pathlib import Path

import afsmc

ROOT = Path(afsmc.__file__).parent
#: layer of each sub-package; top-level modules: errors, tables and metrics (shared utilities
#: over plain values) and cli (the face). A package may import its own layer and those below.
LAYERS = {"errors": 0, "tables": 0, "metrics": 0, "arm": 0, "control": 1, "sim": 2, "scenario": 3,
          "log": 4, "check": 4, "view": 5, "sweep": 6, "bench": 7, "paper": 7, "study": 8,
          "cli": 9, "__init__": 0, "__main__": 9}
#: the jobs of layers 5-8, one per sub-package: no module of one imports a module of another of
#: the same layer except as listed (the paper times each law with bench.cost)
SAME_LAYER_IMPORTS = {("paper", "bench")}


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        out[".".join(("afsmc", *rel.parts)).removesuffix(".__init__")] = path
    return out


def _imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("afsmc"):
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("afsmc"))
    return found


def _layer(module: str) -> int:
    parts = module.split(".")
    return LAYERS[parts[1]] if len(parts) > 1 else 0


def test_every_module_belongs_to_a_known_layer():
    for module in _modules():
        assert module == "afsmc" or module.split(".")[1] in LAYERS, module


def test_no_module_imports_a_higher_layer():
    modules = _modules()
    for module, path in modules.items():
        for imported in _imports(path):
            if imported in modules and imported != "afsmc":
                assert _layer(imported) <= _layer(module), f"{module} imports {imported}"


def test_packages_of_one_layer_import_each_other_only_as_declared():
    modules = _modules()
    for module, path in modules.items():
        for imported in _imports(path):
            if imported not in modules or imported == "afsmc" or len(imported.split(".")) < 3:
                continue
            a, b = module.split(".")[1], imported.split(".")[1]
            if a != b and _layer(module) == _layer(imported):
                assert (a, b) in SAME_LAYER_IMPORTS, f"{module} imports {imported}"


def test_no_module_name_repeats_its_package_name():
    for module in _modules():
        parts = module.split(".")
        if len(parts) == 3:
            assert not parts[2].startswith(parts[1] + "_"), module


def test_there_is_no_import_cycle():
    modules = _modules()
    graph = {m: {i for i in _imports(p) if i in modules and i != m and i != "afsmc"}
             for m, p in modules.items()}
    # a package's __init__ re-exporting its modules is not a cycle of logic
    graph = {m: {i for i in deps if not m.startswith(i + ".")} for m, deps in graph.items()}
    state: dict[str, int] = {}

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for n in graph[m]:
            if state.get(n) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*stack, m, n]))
            if n not in state:
                visit(n, [*stack, m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])


def test_no_module_is_longer_than_about_400_lines():
    for module, path in _modules().items():
        assert len(path.read_text().splitlines()) <= 420, module


def test_each_shipped_paper_step_and_baseline_runs_the_law_its_table_names():
    from afsmc.control.registry import ALIASES, REGISTRY
    from afsmc.scenario.files import read_yaml
    from afsmc.scenario.shipped import law_scenarios, scenario_path

    table = law_scenarios()
    assert set(table) == set(REGISTRY)  # every built-in law has a shipped scenario
    for law, relative in table.items():
        kind = read_yaml(scenario_path(relative))["controller"]["type"]
        assert ALIASES.get(kind, kind) == law, relative
