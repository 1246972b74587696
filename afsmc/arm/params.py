"""Physical parameters of the two-link elbow arm (paper Table 1) and of a grasped payload.

All lengths in metres, masses in kilograms, gravity in m/s^2. Parameters are frozen
dataclasses validated on construction, so an invalid arm can never reach the dynamics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

__all__ = [
    "TABLE1_NOMINAL",
    "TABLE1_TRUE",
    "ArmParams",
    "InvalidParameter",
    "Payload",
    "PlantEffects",
]


class InvalidParameter(ValueError):
    """A physical parameter is not finite, or not in its allowed range.

    ``field`` names the offending parameter (e.g. ``"m1"``) so callers can report it.
    """

    def __init__(self, field_name: str, message: str) -> None:
        super().__init__(f"{field_name}: {message}")
        self.field = field_name
        self.reason = message


def _check_positive(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise InvalidParameter(name, f"must be a number, got {type(value).__name__}")
    if not math.isfinite(value):
        raise InvalidParameter(name, "must be finite")
    if value <= 0:
        raise InvalidParameter(name, "must be > 0")


@dataclass(frozen=True, slots=True)
class ArmParams:
    """Link lengths L1, L2 (m), distal point masses m1, m2 (kg) and gravity g (m/s^2)."""

    L1: float
    L2: float
    m1: float
    m2: float
    g: float = 9.8

    def __post_init__(self) -> None:
        for f in fields(self):
            _check_positive(f.name, getattr(self, f.name))

    def replace(self, **changes: float) -> ArmParams:
        """A copy with some fields changed (validated again)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return ArmParams(**values)

    def as_dict(self) -> dict[str, float]:
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True, slots=True)
class Payload:
    """A grasped object: a point mass ``mass`` (kg) at the contact point.

    ``offset`` (m) is the contact point relative to the link-2 tip, in the link-2 frame:
    ``offset[0]`` along link 2 (beyond the tip when positive), ``offset[1]`` perpendicular to it
    in the arm's plane. The contact point becomes the tool point that the tip sensor measures.
    A payload of mass 0 is a pure tool change (the measured point moves, the dynamics do not).
    """

    mass: float
    offset: tuple[float, float] = field(default=(0.0, 0.0))

    def describe(self) -> str:
        return (f"payload m = {self.mass:g} kg, contact point offset "
                f"({self.offset[0]:g}, {self.offset[1]:g}) m from the link-2 tip")

    def __post_init__(self) -> None:
        if not isinstance(self.mass, (int, float)) or not math.isfinite(self.mass):
            raise InvalidParameter("mass", "must be a finite number")
        if self.mass < 0:
            raise InvalidParameter("mass", "must be >= 0")
        if len(self.offset) != 2 or not all(math.isfinite(v) for v in self.offset):
            raise InvalidParameter("offset", "must be two finite numbers [along, across] in m")
        object.__setattr__(self, "offset", (float(self.offset[0]), float(self.offset[1])))

    def polar(self, L2: float) -> tuple[float, float]:
        """The contact point as (r, phi): distance from the elbow (m), angle from link 2 (rad)."""
        along = L2 + self.offset[0]
        return math.hypot(along, self.offset[1]), math.atan2(self.offset[1], along)


LINK_MODELS = ("point", "rod")


@dataclass(frozen=True, slots=True)
class PlantEffects:
    """What the true arm has beyond eq. (1)'s massless links with point masses at their ends.

    Per joint: ``joint_damping`` (N m s/rad, viscous: tau = -d qd), ``joint_friction``
    (N m, MuJoCo's ``frictionloss``: a dry-friction constraint, no closed form), ``armature``
    (kg m^2, rotor inertia added to M's diagonal). ``links``: ``"point"`` (the paper's point
    masses at the link ends) or ``"rod"`` (each link a uniform rod: mass m at L/2, inertia
    m L^2 / 12 about it). The default is the paper's arm, with nothing added.
    """

    joint_damping: tuple[float, ...] = (0.0, 0.0)
    joint_friction: tuple[float, ...] = (0.0, 0.0)
    armature: tuple[float, ...] = (0.0, 0.0)
    links: str = "point"

    def __post_init__(self) -> None:
        for name in ("joint_damping", "joint_friction", "armature"):
            values = getattr(self, name)
            if len(values) < 1 or not all(math.isfinite(v) and v >= 0 for v in values):
                raise InvalidParameter(name, "must be finite numbers >= 0, one per joint")
            object.__setattr__(self, name, tuple(float(v) for v in values))
        if self.links not in LINK_MODELS:
            raise InvalidParameter("links", f"must be one of {', '.join(LINK_MODELS)}")

    @property
    def rods(self) -> bool:
        return self.links == "rod"

    @property
    def has_friction(self) -> bool:
        """Friction loss is a constraint force in MuJoCo: the analytic model cannot include it."""
        return any(v > 0 for v in self.joint_friction)


#: Paper Table 1, left column: the arm as it really is (the plant).
TABLE1_TRUE = ArmParams(L1=1.0, L2=0.8, m1=5.0, m2=4.0, g=9.8)

#: Paper Table 1, right column: the controller's estimates (L2_hat is printed "0.9 kg": metres).
TABLE1_NOMINAL = ArmParams(L1=1.1, L2=0.9, m1=4.5, m2=3.5, g=9.8)
