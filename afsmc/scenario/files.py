"""Scenario files: YAML in, ``--set`` overrides, validation errors as one line naming the field.

``load_scenario(path, overrides)`` returns a validated ``schema.Scenario`` or raises
``UserError`` with one line naming the file and the field (``step2.yaml: nominal.m1: must be
> 0``); ``to_yaml`` writes the resolved scenario that runs and that the log carries.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from afsmc.control.registry import REGISTRY, UnknownLaw
from afsmc.errors import UserError
from afsmc.scenario.schema import Scenario, validate_scenario

__all__ = [
    "apply_overrides",
    "format_validation_error",
    "load_scenario",
    "parse_overrides",
    "read_yaml",
    "scenario_from_dict",
    "to_yaml",
]

_TAGS = set(REGISTRY) | {
    "circle",
    "figure_eight",
    "minimum_jerk",
    "hold",
    "sine",
    "step",
    "constant",
    "noise",
}
_PHRASES = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
    "extra_forbidden": "unknown key",
    "missing": "required",
    "finite_number": "must be finite",
    "too_short": "needs {min_length} items",
    "too_long": "needs at most {max_length} items",
    "string_pattern_mismatch": "must use only letters, digits, '_', '.' and '-'",
    "string_too_short": "must not be empty",
}


def format_validation_error(exc: ValidationError) -> str:
    """The first error as ``field.path: reason``."""
    err = exc.errors()[0]
    loc = [str(p) for i, p in enumerate(err["loc"]) if not (i > 0 and p in _TAGS)]
    ctx = err.get("ctx") or {}
    kind = err["type"]
    if kind == "union_tag_invalid":
        reason = f"unknown type {ctx.get('tag')!r} (expected one of {ctx.get('expected_tags')})"
    elif kind == "union_tag_not_found":
        reason = "needs a 'type'"
    elif kind in _PHRASES:
        reason = _PHRASES[kind].format(**{k: _num(v) for k, v in ctx.items()})
    elif kind == "value_error":
        reason = str(ctx.get("error", err["msg"]))
    else:
        reason = err["msg"].replace("Input should be", "must be")
    if reason.startswith(("plant.", "nominal.")):
        return reason
    return f"{'.'.join(loc)}: {reason}" if loc else reason


def _num(v: Any) -> Any:
    return f"{v:g}" if isinstance(v, float) else v


def parse_overrides(items: list[str]) -> list[tuple[str, Any]]:
    """``key=value`` strings (dotted keys, YAML-typed values) -> [(key, value)]."""
    out = []
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise UserError(f"--set {item!r}: expected key=value")
        try:
            value = yaml.safe_load(raw) if raw.strip() else None
        except yaml.YAMLError:
            raise UserError(f"--set {key}: value {raw!r} is not valid YAML") from None
        out.append((key.strip(), value))
    return out


def apply_overrides(raw: dict[str, Any], overrides: list[tuple[str, Any]]) -> dict[str, Any]:
    """Set each dotted ``key`` (list items by index) in a copy of ``raw``."""
    import copy

    data = copy.deepcopy(raw)
    for key, value in overrides:
        parts = key.split(".")
        node: Any = data
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise UserError(f"--set {key}: {'.'.join(parts[: i + 1])}: no such list item")
                idx: Any = int(part)
            elif isinstance(node, dict):
                idx = part
            else:
                raise UserError(f"--set {key}: {'.'.join(parts[:i])} is not a mapping")
            if last:
                node[idx] = value
            else:
                if isinstance(node, dict) and node.get(idx) is None:
                    node[idx] = {}
                node = node[idx]
    return data


def scenario_from_dict(raw: Any, *, source: str = "scenario") -> Scenario:
    """Validate a parsed scenario; errors as ``source: field: reason``."""
    if not isinstance(raw, dict):
        kind = "empty" if raw is None else f"a {type(raw).__name__}, not a mapping"
        raise UserError(f"{source}: the scenario is {kind}")
    try:
        return validate_scenario(raw)
    except UnknownLaw as exc:
        raise UserError(f"{source}: controller: {exc}") from None
    except ValidationError as exc:
        raise UserError(f"{source}: {format_validation_error(exc)}") from None


def read_yaml(path: Path | str) -> Any:
    """Parse a YAML file; one-line errors for a missing, unreadable or malformed file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a directory, not a file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{p}: cannot read ({exc.__class__.__name__})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise UserError(f"{p.name}: YAML syntax error{where}") from None


def load_scenario(path: Path | str, overrides: list[tuple[str, Any]] | None = None) -> Scenario:
    """Read, override and validate a scenario file."""
    raw = read_yaml(path)
    if overrides:
        if not isinstance(raw, dict):
            scenario_from_dict(raw, source=Path(path).name)
        raw = apply_overrides(raw, overrides)
    return scenario_from_dict(raw, source=Path(path).name)


def to_yaml(scenario: Scenario) -> str:
    """The resolved scenario (every default filled in) as YAML: what runs and what is logged."""
    data = scenario.model_dump(mode="json", by_alias=True)
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
