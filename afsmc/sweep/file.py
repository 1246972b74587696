"""Robustness sweeps and Monte Carlo over scenarios, on Dask (``afsmc sweep``).

A sweep file names a ``base`` scenario (or a list of them), fixed overrides (``set``), a
Cartesian ``grid`` of values and/or ``random`` draws (``uniform``, ``normal``, ``choice``) with
``samples`` and ``seed``. Fields are the dotted paths of ``--set``. Every grid point is crossed
with the same random samples (common random numbers, so controllers meet the same arms). All
draws are made here, in the driver, from the sweep seed: a sweep is deterministic whatever the
engine. Varying ``controller.type`` replaces the base controller by that type with its defaults
(Table 2 gains where the paper gives them), keeping ``lambda`` and ``feedback``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, overload

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from afsmc.errors import UserError
from afsmc.scenario.files import (
    apply_overrides,
    format_validation_error,
    read_yaml,
    refuse_other_kind,
)

__all__ = ["Sample", "Samples", "SweepSpec", "expand", "load_sweep"]


Num = Annotated[float, Field(allow_inf_nan=False)]


class Distribution(BaseModel):
    """Exactly one of uniform: [low, high], normal: [mu, sigma], choice: [v1, v2, ...]."""

    model_config = ConfigDict(extra="forbid", strict=True)
    uniform: Annotated[list[Num], Field(min_length=2, max_length=2)] | None = None
    normal: Annotated[list[Num], Field(min_length=2, max_length=2)] | None = None
    choice: Annotated[list[Any], Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _one(self) -> Distribution:
        given = [k for k in ("uniform", "normal", "choice") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of uniform: [low, high], normal: [mu, sigma], "
                             "choice: [...]")
        if self.uniform is not None and self.uniform[0] > self.uniform[1]:
            raise ValueError("uniform: [low, high] needs low <= high")
        if self.normal is not None and self.normal[1] < 0:
            raise ValueError("normal: [mu, sigma] needs sigma >= 0")
        return self

    def draw(self, rng: np.random.Generator, n: int) -> list[Any]:
        if self.uniform is not None:
            low, high = self.uniform
            return rng.uniform(low, high, n).tolist()
        if self.normal is not None:
            mu, sigma = self.normal
            return rng.normal(mu, sigma, n).tolist()
        assert self.choice is not None
        return [self.choice[i] for i in rng.integers(0, len(self.choice), n)]


class SweepSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")] = "sweep"
    base: str | Annotated[list[str], Field(min_length=1)]
    set: dict[str, Any] = {}
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] = {}
    random: dict[str, Distribution] = {}
    samples: Annotated[int, Field(ge=1, le=1_000_000)] = 1
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _something_to_do(self) -> SweepSpec:
        overlap = set(self.grid) & set(self.random)
        if overlap:
            raise ValueError(f"{sorted(overlap)[0]}: in both grid and random")
        return self

    @property
    def bases(self) -> list[str]:
        return [self.base] if isinstance(self.base, str) else list(self.base)

    @property
    def varied(self) -> list[str]:
        return [*self.grid, *self.random]


@dataclass(frozen=True)
class Sample:
    """One run of the sweep: its id, base file, varied values and the resolved raw scenario."""

    run_id: int
    base: str
    values: dict[str, Any]
    scenario: dict[str, Any]


def _resolve_base(base: str, sweep_dir: Path) -> Path:
    from afsmc.scenario.shipped import scenarios_dir

    for candidate in (sweep_dir / base, scenarios_dir() / base, Path(base)):
        if candidate.is_file():
            return candidate
    raise UserError(f"base: {base}: no such scenario (looked beside the sweep file and among "
                    "the shipped scenarios)")


def load_sweep(path: Path | str) -> tuple[SweepSpec, dict[str, dict[str, Any]]]:
    """Validate a sweep file and read its base scenarios (by base name)."""
    p = Path(path)
    raw = read_yaml(p)
    if not isinstance(raw, dict):
        what = "empty" if raw is None else "not a mapping"
        raise UserError(f"{p.name}: the sweep file is {what}")
    refuse_other_kind(raw, source=p.name, expected="sweep")
    try:
        spec = SweepSpec.model_validate(raw)
    except ValidationError as exc:
        raise UserError(f"{p.name}: {format_validation_error(exc)}") from None
    bases = {}
    for base in spec.bases:
        try:
            scn = read_yaml(_resolve_base(base, p.parent))
        except UserError as exc:
            raise UserError(f"{p.name}: {exc}") from None
        if not isinstance(scn, dict):
            raise UserError(f"{p.name}: base: {base}: not a scenario mapping")
        bases[base] = scn
    # a field that does not exist is an error of the sweep file, not N failed rows: validate
    # the first sample of every base and grid point and refuse unknown keys
    from afsmc.scenario.files import scenario_from_dict

    for base, scn in bases.items():  # the fixed part must be valid on its own
        scenario_from_dict(_override(scn, spec.set), source=f"{p.name}: set on {base}",
                           imports=True)  # the user runs this sweep file: it is chosen
    n_grid = int(np.prod([len(v) for v in spec.grid.values()])) if spec.grid else 1
    per_base = n_grid * (spec.samples if spec.random else 1)
    stride = spec.samples if spec.random else 1
    for i, sample in enumerate(expand(spec, bases)):
        if (i % per_base) % stride:
            continue
        try:
            scenario_from_dict(sample.scenario, source=p.name, imports=True)
        except UserError as exc:
            if "unknown key" in str(exc) or "unknown type" in str(exc):
                raise
    return spec, bases


def _override(raw: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    values = dict(values)
    out = raw
    if "controller.type" in values:
        old = raw.get("controller") or {}
        keep = {k: old[k] for k in ("lambda", "feedback") if k in old}
        out = dict(raw, controller={**keep, "type": values.pop("controller.type")})
    return apply_overrides(out, list(values.items()))


class Samples(Sequence[Sample]):
    """All samples of a sweep, in run-id order (base x grid point x random sample), each
    built when asked for: a sweep of 10^6 runs holds its draws, not 10^6 scenarios."""

    def __init__(self, spec: SweepSpec, bases: dict[str, dict[str, Any]]) -> None:
        rng = np.random.default_rng(spec.seed)
        self._n = spec.samples if spec.random else 1
        self._draws = {key: dist.draw(rng, self._n) for key, dist in spec.random.items()}
        self._grid = [dict(zip(spec.grid, combo, strict=True))
                      for combo in itertools.product(*spec.grid.values())] or [{}]
        self._spec, self._bases = spec, bases
        self._fixed = {b: _override(bases[b], spec.set) for b in spec.bases}

    def __len__(self) -> int:
        return len(self._spec.bases) * len(self._grid) * self._n

    def representatives(self) -> list[Sample]:
        """A sample of each base and grid point (of every draw where one draws the arm): what
        differs in the columns of their rows (``execute.metric_columns``)."""
        arm = any(k.startswith("plant.arm") for k in self._spec.random)
        return [self[i] for i in range(len(self)) if arm or i % self._n == 0]

    @overload
    def __getitem__(self, i: int) -> Sample: ...

    @overload
    def __getitem__(self, i: slice) -> list[Sample]: ...

    def __getitem__(self, i: int | slice) -> Sample | list[Sample]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        run_id = i % len(self)
        rest, d = divmod(run_id, self._n)
        b, g = divmod(rest, len(self._grid))
        base = self._spec.bases[b]
        values = {**self._grid[g], **{k: v[d] for k, v in self._draws.items()}}
        scenario = _override(self._fixed[base], values)
        scenario["name"] = f"{self._spec.name}_{run_id:05d}"
        return Sample(run_id, base, values, scenario)


def expand(spec: SweepSpec, bases: dict[str, dict[str, Any]]) -> Iterator[Sample]:
    """All samples, in run-id order: base x grid point x random sample (``Samples``)."""
    yield from Samples(spec, bases)
