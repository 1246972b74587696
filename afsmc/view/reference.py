"""The docs' reference pages, generated from the code: every scenario key from the schema
(``afsmc.scenario.schema``, each arm's defaults from its source, ``afsmc.scenario.sources``) and
every law's parameters from its ``Spec`` (``afsmc.control.spec.param``).

Each field states its unit and meaning once, where it is declared; these functions only read
them. ``undocumented`` lists the fields that state neither, which the tests require to be none.
The docs build (``docs/hooks.py``) puts ``scenario_reference()`` and ``law_reference()`` into
the pages; ``python -m afsmc.view.reference scenarios|laws`` prints them.
"""

from __future__ import annotations

import inspect
import json
import sys
import types
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from afsmc.arm.chain import SHIPPED_ARMS
from afsmc.control.registry import ALIASES, REGISTRY
from afsmc.control.spec import LawSpec, paper_defaults
from afsmc.scenario.schema import Scenario
from afsmc.scenario.sources import MJCF_ARM, PAPER_ARM
from afsmc.tables import markdown_table

__all__ = ["law_reference", "scenario_reference", "undocumented"]

#: the arms whose defaults the scenario reference shows: the paper's and every other one (the
#: shipped arms and an MJCF file share one source, so one set of defaults)
ARM_COLUMNS = {PAPER_ARM.name: PAPER_ARM, "any other arm": MJCF_ARM}


@dataclass
class Section:
    """One table of the reference: the fields of one model, at ``path``."""

    path: str  # e.g. "plant.payload", "trajectory (type: circle)"
    model: type[BaseModel]
    raw_path: tuple[str, ...] | None  # where the section sits in a raw scenario (None: a list)
    variant: str | None = None  # the ``type`` of a discriminated section


def _unwrap(ann: Any) -> tuple[Any, list[Any]]:
    """The annotation without ``Annotated``, and the constraints it carried."""
    meta: list[Any] = []
    while get_origin(ann) is Annotated:
        ann, *more = get_args(ann)
        for m in more:
            meta.extend(m.metadata if isinstance(m, FieldInfo) else [m])
    return ann, meta


def _is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _models_in(ann: Any) -> list[type[BaseModel]]:
    """The models an annotation admits (a section, a list of them, a union of variants)."""
    ann, _ = _unwrap(ann)
    if _is_model(ann):
        return [ann]
    return [m for a in get_args(ann) for m in _models_in(a)]


def _constraint(meta: list[Any]) -> str:
    words = []
    for m in meta:
        for attr, sign in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            if getattr(m, attr, None) is not None:
                words.append(f"{sign} {getattr(m, attr):g}")
    return f" {', '.join(words)}" if words else ""


def _length(meta: list[Any]) -> str:
    low = next((m.min_length for m in meta if getattr(m, "min_length", None) is not None), None)
    high = next((m.max_length for m in meta if getattr(m, "max_length", None) is not None), None)
    if low is None and high is None:
        return ""
    if low == high:
        return f" ({low})"
    return f" ({low or 0}-{high})" if high is not None else f" (>= {low})"


def type_text(ann: Any, constraints: list[Any] | None = None) -> str:
    """A field's type in words: ``number > 0``, ``list of number (2-3)``, ``"point" | "rod"``
    (``constraints``: those pydantic moved from the annotation to the field)."""
    ann, meta = _unwrap(ann)
    meta = [*meta, *(constraints or [])]
    origin = get_origin(ann)
    if origin in (Union, types.UnionType):
        options = [a for a in get_args(ann) if a is not type(None)]
        models = [m for a in options for m in _models_in(a)]
        if len(models) > 1 and all("type" in m.model_fields for m in models):
            return "one of: " + ", ".join(_variant(m) for m in models) + " (by `type`)"
        return " or ".join(type_text(a) for a in options)
    if origin is Literal:
        return " | ".join(json.dumps(a) for a in get_args(ann))
    if origin is list:
        return f"list of {type_text(get_args(ann)[0])}{_length(meta)}"
    if origin is dict:
        return f"mapping: name to {type_text(get_args(ann)[1])}"
    if _is_model(ann):
        return "section"
    names = {float: "number", int: "integer", str: "text", bool: "true | false"}
    return names.get(ann, getattr(ann, "__name__", str(ann))) + _constraint(meta)


def _variant(model: type[BaseModel]) -> str:
    return str(get_args(_unwrap(model.model_fields["type"].annotation)[0])[0])


def _sections(model: type[BaseModel], path: str, raw_path: tuple[str, ...] | None
              ) -> Iterator[Section]:
    yield Section(path or "top level", model, raw_path)
    for name, field in model.model_fields.items():
        key = field.alias or name
        sub = f"{path}.{key}" if path else key
        ann, _ = _unwrap(field.annotation)
        listed = get_origin(ann) is list or any(
            get_origin(_unwrap(a)[0]) is list for a in get_args(ann))
        inner: tuple[str, ...] | None = None if raw_path is None or listed else (*raw_path, key)
        models = _models_in(field.annotation)
        if key == "controller":  # the law's own Spec: the law reference
            continue
        if len(models) > 1 and all("type" in m.model_fields for m in models):
            for m in models:
                for s in _sections(m, f"{sub}[]" if listed else sub, inner):
                    if s.model is m:
                        s.path, s.variant = f"{s.path} (type: {_variant(m)})", _variant(m)
                    yield s
        else:
            for m in models:
                yield from _sections(m, f"{sub}[]" if listed else sub, inner)


def _shown(value: Any) -> str:
    if value is PydanticUndefined:
        return "required"
    if isinstance(value, BaseModel):
        return "(section)"
    if isinstance(value, list) and value and isinstance(value[0], BaseModel):
        return json.dumps([v.model_dump(exclude_none=True) for v in value])
    return json.dumps(value)


def _arm_default(source: Any, section: Section, key: str, field: FieldInfo) -> str:
    """The default of ``key`` in ``section`` on an arm: its source's where it fills one."""
    if section.raw_path is not None:
        raw: dict[str, Any] = {"plant": {"arm": source.name if source is PAPER_ARM
                                         else next(iter(SHIPPED_ARMS))}}
        node = raw
        for part in section.raw_path:
            node = node.setdefault(part, {})
        if section.variant is not None:
            node["type"] = section.variant
        filled: Any = source.with_defaults(raw)
        for part in section.raw_path:
            filled = filled.get(part, {}) if isinstance(filled, dict) else {}
        if isinstance(filled, dict) and key in filled and not (
                key == "arm" and section.raw_path == ("plant",)):
            return _shown(filled[key])
    return _shown(field.default)


def _extra(field: FieldInfo) -> dict[str, Any]:
    return field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}


def scenario_reference() -> str:
    """Every key of a scenario file, one table per section: type, unit, default on each arm
    and meaning, as the schema declares them."""
    out = []
    for section in _sections(Scenario, "", ()):
        rows = []
        for name, field in section.model.model_fields.items():
            key = field.alias or name
            if key == "controller":
                rows.append([f"`{key}`", "section", "", "the law's `type`", "", field.description
                             + ": see [the law reference](laws.md)"])
                continue
            if key == "arm" and section.path == "plant":
                defaults = [json.dumps(PAPER_ARM.name), "its name or file"]
            elif isinstance(field.default, BaseModel):
                defaults = ["(section)"] * 2
            else:
                defaults = [_arm_default(src, section, key, field)
                            for src in ARM_COLUMNS.values()]
            rows.append([f"`{key}`", type_text(field.annotation, field.metadata),
                         _extra(field).get("unit") or "-", *defaults, field.description or ""])
        doc = (section.model.__doc__ or "").strip()
        own_doc = doc and section.model.__doc__ != BaseModel.__doc__
        out += [f"### `{section.path}`", "", *([" ".join(doc.split()), ""] if own_doc else []),
                markdown_table(["key", "type", "unit", *[f"default: {a}" for a in ARM_COLUMNS],
                                "meaning"], rows), ""]
    return "\n".join(out)


def _law_rows(spec: type[BaseModel], paper: type[BaseModel], shared: bool) -> list[list[str]]:
    """A law's parameters (sub-fields of a section as ``section.key``); ``shared``: only the
    fields every law has from ``LawSpec``, else only the law's own."""
    rows = []
    for name, field in spec.model_fields.items():
        if name == "type" or (name in LawSpec.model_fields) != shared:
            continue
        key, extra = field.alias or name, _extra(field)
        tune = extra.get("tune")
        tuning = "-" if tune is None else f"{tune[0]:g} .. {tune[1]:g}" + (
            " (log)" if extra.get("log") else "")
        default, on_paper = field.default, paper.model_fields[name].default
        if isinstance(default, BaseModel):
            rows.append([f"`{key}`", extra.get("unit") or "-", "(section)", "(section)", tuning,
                         field.description or ""])
            for sub_name, sub in type(default).model_fields.items():
                rows.append([f"`{key}.{sub_name}`", _extra(sub).get("unit") or "-",
                             _shown(getattr(default, sub_name)),
                             _shown(getattr(on_paper, sub_name)), _tuning(sub),
                             sub.description or ""])
            continue
        rows.append([f"`{key}`", extra.get("unit") or "-", _shown(default), _shown(on_paper),
                     tuning, field.description or ""])
    return rows


def _tuning(field: FieldInfo) -> str:
    tune = _extra(field).get("tune")
    return "-" if tune is None else f"{tune[0]:g} .. {tune[1]:g}" + (
        " (log)" if _extra(field).get("log") else "")


LAW_HEADER = ["parameter", "unit", "default: any arm", "default: the paper's arm",
              "tuning range", "meaning"]


def law_reference() -> str:
    """Every built-in law: its equation (the class docstring) and its parameters, as its Spec
    declares them; the parameters every law shares first."""
    first = next(iter(REGISTRY.values()))
    out = ["## Parameters every law has", "",
           " ".join((LawSpec.__doc__ or "").split()), "",
           markdown_table(LAW_HEADER, _law_rows(first.Spec, paper_defaults(first.Spec), True)),
           ""]
    aliases = {new: old for old, new in ALIASES.items()}
    for name, law in REGISTRY.items():
        also = f" (also `{aliases[name]}`)" if name in aliases else ""
        rows = _law_rows(law.Spec, paper_defaults(law.Spec), False)
        out += [f"## `{name}`{also}", "", "```text", inspect.cleandoc(law.__doc__ or ""), "```",
                "",
                f"`{law.__module__}.{law.__name__}`, parameters `{law.Spec.__module__}."
                f"{law.Spec.__name__}`.", "",
                markdown_table(LAW_HEADER, rows) if rows else "No parameters of its own.", ""]
    return "\n".join(out)


def _all_models() -> Iterator[type[BaseModel]]:
    seen: set[type] = set()
    stack: list[type[BaseModel]] = [Scenario, *(law.Spec for law in REGISTRY.values())]
    while stack:
        model = stack.pop()
        if model in seen:
            continue
        seen.add(model)
        yield model
        for field in model.model_fields.values():
            stack.extend(_models_in(field.annotation))
            if isinstance(field.default, BaseModel):
                stack.append(type(field.default))


def undocumented(models: list[type[BaseModel]] | None = None) -> list[str]:
    """``Model.field`` of every field (of the scenario schema and every built-in law's Spec,
    sections included, unless ``models`` are given) without a meaning or without a unit (an
    empty unit states a pure number): the docs cannot say what it is."""
    missing = []
    for model in models if models is not None else list(_all_models()):
        for name, field in model.model_fields.items():
            if not (field.description or "").strip() or "unit" not in _extra(field):
                missing.append(f"{model.__module__}.{model.__qualname__}.{name}")
    return sorted(set(missing))


if __name__ == "__main__":
    page = {"scenarios": scenario_reference, "laws": law_reference}
    if len(sys.argv) != 2 or sys.argv[1] not in page:
        sys.exit("usage: python -m afsmc.view.reference scenarios|laws")
    print(page[sys.argv[1]]())
