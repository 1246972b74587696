"""The docs build's one hook: generated parts of the pages, made from the code at build time.

A page holds a marker, ``<!-- afsmc:NAME -->``, where a generated part goes; the build replaces
it (an unknown marker fails the build). Nothing generated is committed, so no page can drift
from the code it describes:

- ``scenarios``: every scenario key (``afsmc.view.reference.scenario_reference``);
- ``laws``: every law's equation and parameters (``afsmc.view.reference.law_reference``);
- ``performance``: the figures of ``docs/data/bench.json`` (``afsmc.bench.page``);
- ``layers``: the layers and what each may import (``tests/test_layers.py``, their one home);
- ``tolerances``: each check's tolerance (``afsmc.check.tolerances``, ``ARM_TOLERANCES``).
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = re.compile(r"<!-- afsmc:([a-z_]+) -->")


def _layers_module():
    spec = importlib.util.spec_from_file_location("afsmc_layer_rules",
                                                  ROOT / "tests" / "test_layers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def layers() -> str:
    """The layers as a picture and a table, from the rules the tests hold."""
    rules = _layers_module()
    by_layer: dict[int, list[str]] = {}
    for name, layer in rules.LAYERS.items():
        if name in ("__init__", "__main__"):
            continue
        by_layer.setdefault(layer, []).append(name)
    width = max(len("  ".join(f"[{n}]" for n in names)) for names in by_layer.values()) + 12
    picture = []
    for layer in sorted(by_layer, reverse=True):
        boxes = "  ".join(f"[{n}]" for n in by_layer[layer])
        picture.append(f"layer {layer}  {boxes}".ljust(width))
        if layer != min(by_layer):
            picture.append("   |".ljust(width))
            picture.append("   v  may import".ljust(width))
    same = ", ".join(f"`{a}` imports `{b}`" for a, b in sorted(rules.SAME_LAYER_IMPORTS))
    rows = ["| layer | packages and modules | may import, besides its own package |",
            "|---|---|---|"]
    for layer in sorted(by_layer):
        below = [n for lay in sorted(by_layer) if lay < layer for n in by_layer[lay]]
        rows.append(f"| {layer} | {', '.join(f'`{n}`' for n in by_layer[layer])} | "
                    f"{', '.join(f'`{n}`' for n in below) or 'only its own layer'} |")
    return "\n".join(["```text", *picture, "```", "", *rows, "",
                      f"Two packages of one layer do not import each other, except "
                      f"{same or 'none'}."])


def tolerances() -> str:
    """Each check's tolerance on the paper's arm and on any other arm."""
    from afsmc.check.pinocchio_checks import ARM_TOLERANCES
    from afsmc.check.pinocchio_model import PINOCCHIO_TOLERANCE
    from afsmc.check.tolerances import TOLERANCES

    paper = {**TOLERANCES, "pinocchio": PINOCCHIO_TOLERANCE}
    rows = ["| check | the paper's arm | any other arm |", "|---|---|---|"]
    for name in dict.fromkeys([*paper, *ARM_TOLERANCES]):
        cells = [f"{d[name]:g}" if name in d else "-" for d in (paper, ARM_TOLERANCES)]
        rows.append(f"| `{name}` | {cells[0]} | {cells[1]} |")
    return "\n".join(rows)


def _generated(name: str) -> str:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    if name == "scenarios":
        from afsmc.view.reference import scenario_reference
        return scenario_reference()
    if name == "laws":
        from afsmc.view.reference import law_reference
        return law_reference()
    if name == "performance":
        from afsmc.bench.page import DEFAULT_JSON, performance_figures
        return performance_figures(ROOT / DEFAULT_JSON)
    if name == "layers":
        return layers()
    if name == "tolerances":
        return tolerances()
    raise ValueError(f"<!-- afsmc:{name} -->: no such generated part")


def on_page_markdown(markdown: str, page, config, files) -> str:
    return MARKER.sub(lambda m: _generated(m.group(1)), markdown)
