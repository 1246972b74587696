"""Where a quantized measurement may round differently in the log and in its analytic rerun.

With ``noise.quantization`` the controller sees round(v / step) * step. The analytic rerun and
the MuJoCo run agree to ~1e-12 in q and x, so they round the same unless the measured value lies
closer than that to a rounding boundary ((n + 1/2) step): there the two runs may get measurements
one step apart, and from then on they are different closed loops (the rerun checks would FAIL a
log that is right). ``first_rounding_tie`` finds the first control step at which the rerun's
measurement lies within ``margin`` of a boundary, the margin being a multiple of how closely the
two runs agreed before they parted. The rerun is compared before that step only; the per-step
replay, which uses the logged torques, covers every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["AGREEMENT_FACTOR", "RoundingTie", "boundary_distance", "first_rounding_tie"]

AGREEMENT_FACTOR = 10.0  # margin = this x the largest difference seen before the runs parted
MARGIN_FLOOR = 1e-15  # rad or m: differences below it are rounding of the last digit


@dataclass(frozen=True)
class RoundingTie:
    """The control step, the quantity ("joint_position" or "tip_position"), the distance of the
    rerun's measurement from the boundary and the margin it fell within (rad or m)."""

    step: int
    quantity: str
    distance: float
    margin: float

    def describe(self, t: float) -> str:
        unit = "rad" if self.quantity == "joint_position" else "m"
        return (f"at t = {t:.6g} s the rerun's quantized {self.quantity} lies {self.distance:.2g} "
                f"{unit} from a rounding boundary, within {self.margin:.2g} {unit} "
                f"({AGREEMENT_FACTOR:g}x the two runs' agreement before): the log and the rerun "
                "may round it differently and part there, so the rerun is compared before it")


def boundary_distance(values: np.ndarray, step: float) -> np.ndarray:
    """Distance (units of ``values``) of each value from the nearest rounding boundary of
    round(v / step) * step, i.e. from the nearest (n + 1/2) step; shape of ``values``."""
    scaled = np.asarray(values, dtype=float) / step
    return np.abs(scaled - np.floor(scaled) - 0.5) * step


def first_rounding_tie(measured: dict[str, np.ndarray], steps: dict[str, float],
                       agreement: dict[str, float], *, before: int) -> RoundingTie | None:
    """The first step < ``before`` at which a quantized measurement is within the margin.

    ``measured[name]``: the rerun's measurement before rounding, (N, 2) per control step;
    ``steps[name]``: its resolution (0: not quantized); ``agreement[name]``: the largest
    log-vs-rerun difference of the underlying quantity before the runs parted (same unit).
    """
    best: RoundingTie | None = None
    for name, values in measured.items():
        step = steps.get(name, 0.0)
        if step <= 0.0:
            continue
        margin = max(AGREEMENT_FACTOR * agreement[name], MARGIN_FLOOR)
        dist = boundary_distance(values[:before], step).min(axis=1)
        hits = np.flatnonzero(dist < margin)
        if len(hits) and (best is None or hits[0] < best.step):
            best = RoundingTie(int(hits[0]), name, float(dist[hits[0]]), margin)
    return best
