"""How a control law declares its parameters: one pydantic model per law, beside the law.

Each law class names its ``Spec``: the scenario file's ``controller`` section for that law, with
every parameter's unit, default (the paper's Table 2 where it gives one) and admissible range in
one place. The scenario schema, ``--set`` checks, the docs (``afsmc laws``) and the tuning study
read them from there. ``tune=(low, high)`` in a field's ``json_schema_extra`` is the range the
tuning study searches (log-uniform when ``log=True``).

One Spec serves every arm: a per-axis gain (``Gain``) is one number (every axis) or m numbers,
one per task axis; a gain matrix (``GainMatrix``) one number, m numbers (its diagonal) or an
m x m matrix; the law checks the count against its arm's m. A field's ``paper=`` value is its
default on the paper's two-link arm (Table 2, where the paper gives one): ``paper_defaults``
makes the Spec the paper arm's scenarios validate with, so Table 2 has one home, beside each
gain's declaration. (``PosPair`` and ``Matrix2``, exactly two values and a 2x2 matrix, remain
for laws of one's own written for the two-link arm.)
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model
from pydantic.fields import FieldInfo

__all__ = [
    "Finite",
    "Gain",
    "GainMatrix",
    "LawSpec",
    "Matrix2",
    "NonNeg",
    "NonNegGain",
    "NonNegPair",
    "NullspaceSpec",
    "Pair",
    "Pos",
    "PosPair",
    "RegularisationSpec",
    "RulesSpec",
    "Strict",
    "describe",
    "paper_defaults",
    "param",
]

Pos = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]
PosPair = Annotated[list[Pos], Field(min_length=2, max_length=2)]
NonNegPair = Annotated[list[NonNeg], Field(min_length=2, max_length=2)]
Matrix2 = Annotated[list[Pair], Field(min_length=2, max_length=2)]
#: a per-axis gain: one number (every axis) or m numbers (``afsmc.control.base.per_axis``)
Gain = Pos | list[Pos]
NonNegGain = NonNeg | list[NonNeg]
#: a gain matrix: one number, m numbers (its diagonal) or m x m numbers (``gain_matrix``)
GainMatrix = Pos | list[Pos] | list[list[Finite]]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=True)


def param(default: Any, unit: str, doc: str, *, tune: tuple[float, float] | None = None,
          log: bool = False, alias: str | None = None, paper: Any = None) -> Any:
    """A documented field (a law parameter, or a scenario key): its default (``...``:
    required), unit (SI), meaning, the range the tuning study searches and ``paper``, its
    default on the paper's two-link arm (None: ``default`` there too). The docs' reference
    pages are generated from these."""
    extra: dict[str, Any] = {"unit": unit}
    if paper is not None:
        extra["paper"] = paper
    if tune is not None:
        extra["tune"] = [float(tune[0]), float(tune[1])]
        extra["log"] = log
    return Field(default, description=doc, alias=alias, json_schema_extra=extra)


class RulesSpec(Strict):
    """Gaussian rule base on s (eq. 57): ``count`` evenly spaced centres on [-half_range,
    half_range] (m/s), width = spacing; or explicit ``centres``/``widths`` (m/s)."""

    count: Annotated[int, Field(ge=2, le=25)] = param(5, "", "number of rules, evenly spaced")
    half_range: Pos = param(0.2, "m/s", "half range of the rule centres", tune=(0.02, 2.0),
                            log=True)
    centres: list[Finite] | None = param(None, "m/s", "explicit rule centres (instead of count "
                                         "and half_range)")
    widths: list[Pos] | None = param(None, "m/s", "explicit rule widths, one per centre")


class NullspaceSpec(Strict):
    """The posture term for n > m: kp (1/s^2), kd (1/s); ``posture`` (rad, n) or None (the
    initial joint angles)."""

    kp: NonNeg = param(20.0, "1/s^2", "posture stiffness")
    kd: NonNeg = param(5.0, "1/s", "posture damping")
    posture: list[Finite] | None = param(None, "rad", "the joint angles held (n; default: the "
                                         "initial ones)")


class RegularisationSpec(Strict):
    """(J M^-1 J^T)^-1 drops singular values below ``rcond`` x the largest (mjctrl: 1e-2)."""

    rcond: Annotated[float, Field(gt=0, lt=1)] = param(1e-2, "", "singular values below "
                                                       "rcond x the largest are dropped")


class LawSpec(Strict):
    """What every law's section shares: its ``type``, lambda (1/s) of s = edot + lambda e, the
    source of the task-space feedback (the tip sensor, or the nominal kinematics), the
    null-space posture term (n > m) and the regularisation of M_x."""

    type: str = param(..., "", "the law: a built-in name, a name an installed package "
                      "registers, or package.module:Class")
    lam: Gain = param(30.0, "1/s", "sliding surface slope, s = edot + lambda e (Table 2 on "
                      "the paper's arm)", tune=(5.0, 200.0), log=True, alias="lambda",
                      paper=[35.0, 70.0])
    feedback: Literal["sensor", "nominal_fk"] = param(
        "sensor", "", "task-space feedback: the tip sensor, or the nominal kinematics of q")
    nullspace: NullspaceSpec = param(NullspaceSpec(), "", "posture term (n > m): kp, kd, "
                                     "posture")
    regularisation: RegularisationSpec = param(RegularisationSpec(), "",
                                               "pseudo-inverse threshold of M_x (n > m arms)")


@functools.cache
def paper_defaults(spec: type[Strict]) -> type[Strict]:
    """``spec`` with each field's ``paper=`` value as its default: the Spec of the law on the
    paper's two-link arm (``spec`` itself when no field has one)."""
    fields: dict[str, Any] = {}
    for key, field in spec.model_fields.items():
        extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
        if "paper" in extra:
            fields[key] = (field.annotation,
                           FieldInfo.merge_field_infos(field, default=extra["paper"]))
    if not fields:
        return spec
    model = create_model(spec.__name__, __base__=spec, **fields)
    model.__doc__ = spec.__doc__
    model.__module__ = spec.__module__
    return model


def describe(spec: type[Strict]) -> list[dict[str, Any]]:
    """One row per parameter of a law's ``Spec``: name (as written in a scenario), unit,
    default, its default on the paper's arm, tuning range (or None) and meaning; for the docs
    and ``afsmc laws``."""
    rows = []
    for key, field in spec.model_fields.items():
        if key == "type":
            continue
        extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
        default = field.default
        if isinstance(default, BaseModel):
            default = default.model_dump(exclude_none=True)
        rows.append({"name": field.alias or key, "unit": extra.get("unit", ""),
                     "default": default, "paper": extra.get("paper", default),
                     "tune": extra.get("tune"), "doc": field.description or ""})
    return rows
