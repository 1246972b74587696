"""Plain-text and Markdown tables for the command line and the reports."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["SCIENTIFIC", "fmt", "markdown_table", "sci", "text_table"]

#: one number format for measured values in a table: three significant digits, scientific
SCIENTIFIC = ".2e"


def fmt(value: object, spec: str = ".3g") -> str:
    if isinstance(value, float):
        if value != value:  # NaN
            return "-"
        return format(value, spec)
    return str(value)


def sci(value: object, *more: object, sep: str = " / ") -> str:
    """``value`` (and any ``more``) in the table format SCIENTIFIC, e.g. "1.70e+02 / 1.50e+02";
    NaN or None is "-"."""
    return sep.join("-" if v is None else fmt(float(v), SCIENTIFIC)  # type: ignore[arg-type]
                    for v in (value, *more))


def text_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    cells = [list(header)] + [[fmt(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in
                       enumerate(zip(row, widths, strict=True))) for row in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A GitHub Markdown table; a "|" inside a cell is escaped so it cannot split the cell."""

    def cell(c: object) -> str:
        return fmt(c).replace("|", "\\|")

    out = ["| " + " | ".join(cell(h) for h in header) + " |",
           "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(out)
