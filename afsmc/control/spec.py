"""How a control law declares its parameters: one pydantic model per law, beside the law.

Each law class names its ``Spec``: the scenario file's ``controller`` section for that law, with
every parameter's unit, default (the paper's Table 2 where it gives one) and admissible range in
one place. The scenario schema, ``--set`` checks, the docs (``afsmc laws``) and the tuning study
read them from there. ``tune=(low, high)`` in a field's ``json_schema_extra`` is the range the
tuning study searches (log-uniform when ``log=True``).

Shapes: a ``PosPair`` is one value per task-space axis [x, y]; a ``Matrix2`` a 2x2 gain matrix.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "Finite",
    "LawSpec",
    "Matrix2",
    "NonNeg",
    "NonNegPair",
    "Pair",
    "Pos",
    "PosPair",
    "RulesSpec",
    "Strict",
    "describe",
    "param",
]

Pos = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]
PosPair = Annotated[list[Pos], Field(min_length=2, max_length=2)]
NonNegPair = Annotated[list[NonNeg], Field(min_length=2, max_length=2)]
Matrix2 = Annotated[list[Pair], Field(min_length=2, max_length=2)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=True)


def param(default: Any, unit: str, doc: str, *, tune: tuple[float, float] | None = None,
          log: bool = False, alias: str | None = None) -> Any:
    """A law parameter: its default, unit (SI), meaning and the range the tuning study searches."""
    extra: dict[str, Any] = {"unit": unit}
    if tune is not None:
        extra["tune"] = [float(tune[0]), float(tune[1])]
        extra["log"] = log
    return Field(default, description=doc, alias=alias, json_schema_extra=extra)


class RulesSpec(Strict):
    """Gaussian rule base on s (eq. 57): ``count`` evenly spaced centres on [-half_range,
    half_range] (m/s), width = spacing; or explicit ``centres``/``widths`` (m/s)."""

    count: Annotated[int, Field(ge=2, le=25)] = 5
    half_range: Pos = param(0.2, "m/s", "half range of the rule centres", tune=(0.02, 2.0),
                            log=True)
    centres: list[Finite] | None = None
    widths: list[Pos] | None = None


class LawSpec(Strict):
    """What every law's section shares: its ``type``, lambda (1/s) of s = edot + lambda e, and
    the source of the task-space feedback (the tip sensor, or the nominal kinematics)."""

    type: str
    lam: PosPair = param([35.0, 70.0], "1/s", "sliding surface slope, s = edot + lambda e "
                         "(Table 2)", tune=(5.0, 200.0), log=True, alias="lambda")
    feedback: Literal["sensor", "nominal_fk"] = param(
        "sensor", "", "task-space feedback: the tip sensor, or the nominal kinematics of q")


def describe(spec: type[Strict]) -> list[dict[str, Any]]:
    """One row per parameter of a law's ``Spec``: name (as written in a scenario), unit,
    default, tuning range (or None) and meaning; for the docs and ``afsmc laws``."""
    rows = []
    for key, field in spec.model_fields.items():
        if key == "type":
            continue
        extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
        default = field.default
        if isinstance(default, BaseModel):
            default = default.model_dump(exclude_none=True)
        rows.append({"name": field.alias or key, "unit": extra.get("unit", ""),
                     "default": default, "tune": extra.get("tune"),
                     "doc": field.description or ""})
    return rows
