"""A measured figure is a median with its spread, and a target is judged against both.

A shared 2-core VM drifts by tens of per cent over seconds, so one number is not a measurement:
every figure of ``afsmc bench`` and ``bench/outside.py`` keeps its repeats and is stated as
its median and spread: the interquartile range (25th to 75th percentile, numpy's linear
interpolation) over the repeats, with the min and max beside it in the JSON. The quartiles, not
the extremes, because a VM that stalls for a moment in one repeat out of nine says nothing
about the code. A target is

- ``met`` when the median meets it and the spread is smaller than the median's distance to it,
- ``NOT met`` when the median misses it and the spread is smaller than that distance,
- ``within noise`` when the spread is larger than the distance: the repeats do not decide it,
  and it is not rounded into a pass (``bench/check_targets.py`` exits 1 on it as on a miss).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = ["MET", "NOT_MET", "WITHIN_NOISE", "Figure", "Target", "judge"]

MET, NOT_MET, WITHIN_NOISE = "met", "NOT met", "within noise"


@dataclass(frozen=True)
class Figure:
    """Median, quartiles (``low``, ``high``), extremes and count of one figure's repeats."""

    median: float
    low: float
    high: float
    n: int
    min: float
    max: float

    @classmethod
    def of(cls, values: Sequence[float] | np.ndarray) -> Figure:
        v = np.asarray(values, dtype=float)
        if v.size == 0:
            raise ValueError("a figure needs at least one measurement")
        q1, med, q3 = np.percentile(v, [25, 50, 75])
        return cls(float(med), float(q1), float(q3), int(v.size), float(v.min()),
                   float(v.max()))

    @property
    def spread(self) -> float:
        """The interquartile range."""
        return self.high - self.low

    def text(self, fmt: str = ".2f") -> str:
        """``1.15 (IQR 1.12-1.19, n=9)``: the median, then the spread it was measured with."""
        return f"{self.median:{fmt}} (IQR {self.low:{fmt}}-{self.high:{fmt}}, n={self.n})"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Figure:
        return cls(float(d["median"]), float(d["low"]), float(d["high"]), int(d["n"]),
                   float(d["min"]), float(d["max"]))


@dataclass(frozen=True)
class Target:
    """``value <= bound`` (``at_most``) or ``value >= bound``."""

    bound: float
    at_most: bool = True

    def __str__(self) -> str:
        return f"{'<=' if self.at_most else '>='} {self.bound:g}"

    def holds(self, value: float) -> bool:
        return value <= self.bound if self.at_most else value >= self.bound


def judge(figure: Figure, target: Target) -> str:
    """``met``, ``NOT met`` or ``within noise`` (the spread is larger than the median's
    distance to the bound, so the repeats cannot tell which side it is on)."""
    if figure.spread > abs(target.bound - figure.median):
        return WITHIN_NOISE
    return MET if target.holds(figure.median) else NOT_MET
