"""The docs' performance figures, rendered from the JSON that ``afsmc bench --json FILE`` (or
``bench/check_targets.py --json FILE``) writes: no figure is typed by hand.

The page states when, on which machine (CPU, cores, load) and with which versions the figures
were measured; without a JSON it says that nothing was measured and which command measures.
``python -m afsmc.bench.page FILE`` prints the page's figures.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["DEFAULT_JSON", "MEASURE_COMMAND", "performance_figures"]

#: where the docs build reads the figures (relative to the repository root)
DEFAULT_JSON = "docs/data/bench.json"
MEASURE_COMMAND = f"afsmc bench --json {DEFAULT_JSON}"


def _machine_line(machine: dict[str, Any]) -> str:
    def get(key: str) -> str:
        value = machine.get(key)
        return "unknown" if value is None else str(value)

    load = machine.get("load_average")
    return (f"Measured on {get('date')}: {get('cpu')}, {get('cores')} cores "
            f"({get('platform')}), load average {'unknown' if load is None else f'{load:.1f}'}"
            f"; Python {get('python')}, MuJoCo {get('mujoco')}, numba {get('numba')}, "
            f"numpy {get('numpy')}, afsmc {get('afsmc')}.")


def _as_markdown(text: str) -> str:
    """``format_table``'s text as Markdown: its tables kept, every other line a list item."""
    out: list[str] = []
    for line in text.splitlines():
        if line.startswith("|") or not line.strip():
            out.append(line)
        else:
            if out and out[-1].startswith("|"):
                out.append("")
            out.append(f"- {line.strip()}")
    return "\n".join(out)


def performance_figures(path: Path | str = DEFAULT_JSON) -> str:
    """The figures of one benchmark run as Markdown, or what to run when there is none."""
    from afsmc.bench.suite import format_table

    p = Path(path)
    if not p.is_file():
        return (f"**Not measured on this machine yet.** Run `{MEASURE_COMMAND}` (about five "
                "minutes, on an otherwise idle machine), then build the docs again: this page "
                "shows that file's figures, with the date, the machine and the versions.")
    res = json.loads(p.read_text(encoding="utf-8"))
    lines = [_machine_line(res.get("machine", {})), ""]
    if res.get("quick"):
        lines += ["**A smoke run (`--quick`)**: short runs that test the benchmark, not "
                  "figures to read or compare.", ""]
    lines += [f"Each figure is the median of {res.get('repeats', '?')} repeats, with its "
              "interquartile range in brackets where it has one.", "",
              _as_markdown(format_table(res)), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(performance_figures(sys.argv[1] if len(sys.argv) > 1 else DEFAULT_JSON))
