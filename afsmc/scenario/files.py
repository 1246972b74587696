"""Scenario files: YAML in, ``--set`` overrides, validation errors as one line naming the field.

``load_scenario(path, overrides)`` returns a validated ``schema.Scenario`` or raises
``UserError`` with one line naming the file and the field (``step2.yaml: nominal.m1: must be
> 0``). Numbers are read as Python writes them (``1e-6`` is a float: ``yaml_io``);
``to_yaml`` writes the resolved scenario that runs and that the log carries.
"""

from __future__ import annotations

import difflib
import json
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from afsmc.control.registry import REGISTRY, Imports, UnknownLaw, resolve_law
from afsmc.errors import UserError
from afsmc.scenario.schema import Scenario, validate_scenario
from afsmc.scenario.yaml_io import dump_yaml, load_yaml

__all__ = [
    "apply_overrides",
    "file_kind",
    "format_validation_error",
    "load_scenario",
    "parse_overrides",
    "read_yaml",
    "refuse_other_kind",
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
    "named_task",
    "partial_task",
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


def _branch(part: Any) -> bool:
    """A loc entry that names a member of a plain union (a gain's number or list of numbers)."""
    return isinstance(part, str) and (part.startswith("list[") or part.startswith("constrained-")
                                      or part in ("float", "int"))


def _location(err: Any) -> str:
    """The dotted field path of one pydantic error, without the union tags."""
    return ".".join(str(p) for i, p in enumerate(err["loc"])
                    if not (i > 0 and (p in _TAGS or _branch(p))))


def _first_error(exc: ValidationError) -> Any:
    """The first error; of a plain union (one number or a list), the error of the member the
    input has the shape of (a list's error names its item), not the first member's."""
    errors = exc.errors()
    err = errors[0]
    cut = next((i for i, p in enumerate(err["loc"]) if i > 0 and _branch(p)), None)
    if cut is None or not isinstance(err.get("input"), list) or str(err["loc"][cut]).startswith(
            "list["):
        return err
    head = err["loc"][:cut]
    for other in errors[1:]:
        loc = other["loc"]
        if loc[:cut] == head and len(loc) > cut and str(loc[cut]).startswith("list["):
            return other
    return err


def format_validation_error(exc: ValidationError) -> str:
    """The first error as ``field.path: reason``."""
    err = _first_error(exc)
    loc = _location(err)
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
    if reason.startswith(("plant.", "nominal.", "trajectory.", "initial.")):
        return reason
    return f"{loc}: {reason}" if loc else reason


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
            value = load_yaml(raw) if raw.strip() else None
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


def scenario_from_dict(raw: Any, *, source: str = "scenario",
                       imports: Imports = False) -> Scenario:
    """Validate a parsed scenario; errors as ``source: field: reason``. A ``controller.type``
    import path is imported only when ``imports`` allows it (``afsmc.control.registry``): pass
    True only for the content of a file the user runs."""
    if not isinstance(raw, dict):
        kind = "empty" if raw is None else f"a {type(raw).__name__}, not a mapping"
        raise UserError(f"{source}: the scenario is {kind}")
    try:
        return validate_scenario(raw, imports=imports)
    except UnknownLaw as exc:
        raise UserError(f"{source}: {exc.field}: {exc}") from None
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
        return load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise UserError(f"{p.name}: YAML syntax error{where}") from None


def file_kind(raw: Any) -> str | None:
    """``"sweep"`` or ``"scenario"`` when a parsed file plainly is one (a sweep names a
    ``base`` and no ``controller``; a scenario the reverse), else None."""
    if not isinstance(raw, dict):
        return None
    if "base" in raw and "controller" not in raw:
        return "sweep"
    if "controller" in raw and "base" not in raw:
        return "scenario"
    return None


def refuse_other_kind(raw: Any, *, source: str, expected: str) -> None:
    """One line saying that a sweep file was given where a scenario was expected, or back."""
    found = file_kind(raw)
    if found is None or found == expected:
        return
    if found == "sweep":
        raise UserError(f"{source}: looks like a sweep file (it has 'base' and no "
                        "'controller'); run it with afsmc sweep")
    raise UserError(f"{source}: looks like a scenario file (it has 'controller' and no "
                    "'base'); run it with afsmc run")


def _show(value: Any) -> str:
    """A --set value as the user would have typed it."""
    if isinstance(value, str):
        return value
    return "null" if value is None else json.dumps(value)


def _unknown_key(key: str, raw: dict[str, Any], imports: Imports) -> str:
    """``unknown key 'durration'`` and, when one is near, ``(did you mean 'duration'?)``."""
    *parents, leaf = key.split(".")
    node: Any = raw
    for part in parents:
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            node = node.get(part) if isinstance(node, dict) else None
    known = set(node) if isinstance(node, dict) else set()
    if not parents:
        known |= {f.alias or name for name, f in Scenario.model_fields.items()}
    if parents == ["controller"] and isinstance(node, dict):
        try:
            spec = resolve_law(str(node.get("type")), imports=imports).Spec
            known |= {f.alias or name for name, f in spec.model_fields.items()}
        except UnknownLaw:
            pass
    near = difflib.get_close_matches(leaf, sorted(known), n=1)
    return f"unknown key {leaf!r}" + (f" (did you mean {near[0]!r}?)" if near else "")


def _blame_override(exc: ValidationError, raw: dict[str, Any],
                    overrides: list[tuple[str, Any]], imports: Imports) -> str | None:
    """The ``--set key=value: ...`` line when the first error lies under an override's key."""
    err = _first_error(exc)
    loc = _location(err)
    for key, value in reversed(overrides):  # the last --set of a key is the one that counts
        if not (loc == key or loc.startswith(f"{key}.") or key.startswith(f"{loc}.")):
            continue
        flag = f"--set {key}={_show(value)}"
        if err["type"] == "extra_forbidden" and loc == key:
            return f"{flag}: {_unknown_key(key, raw, imports)}"
        return f"{flag}: {format_validation_error(exc)}"
    return None


def load_scenario(path: Path | str, overrides: list[tuple[str, Any]] | None = None, *,
                  imports: Imports = True) -> Scenario:
    """Read, override and validate a scenario file the user runs (running a file is choosing
    it: its ``controller.type`` import path is imported unless ``imports`` says otherwise). An
    error that an override causes names the ``--set``, one of the file names the file."""
    raw = read_yaml(path)
    source = Path(path).name
    refuse_other_kind(raw, source=source, expected="scenario")
    if not isinstance(raw, dict) or not overrides:
        return scenario_from_dict(raw, source=source, imports=imports)
    data = apply_overrides(raw, overrides)
    try:
        return validate_scenario(data, imports=imports)
    except UnknownLaw as exc:
        flag = next((f"--set {k}={_show(v)}" for k, v in reversed(overrides)
                     if k in ("controller", "controller.type")), source)
        raise UserError(f"{flag}: {exc.field}: {exc}") from None
    except ValidationError as exc:
        blamed = _blame_override(exc, raw, overrides, imports)
        if blamed is not None:
            raise UserError(blamed) from None
        scenario_from_dict(raw, source=source, imports=imports)  # the file's own error, if any
        flags = " ".join(f"--set {k}={_show(v)}" for k, v in overrides)
        raise UserError(f"{flags}: {format_validation_error(exc)}") from None


def to_yaml(scenario: Scenario) -> str:
    """The resolved scenario (every default filled in) as YAML: what runs and what is logged."""
    data = scenario.model_dump(mode="json", by_alias=True)
    return dump_yaml(data, sort_keys=False, default_flow_style=None, width=100)
