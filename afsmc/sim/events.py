"""Payload events over time: which payload the arm holds at time t (one home for that rule).

An event at time t_e applies from the control step whose time t_k satisfies t_e <= t_k (to
within ``EVENT_TIME_TOLERANCE``, the float slack of t_k = k dt), and holds until the next one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, Protocol

import numpy as np

from afsmc.arm.params import Payload

__all__ = ["EVENT_TIME_TOLERANCE", "PayloadChange", "changes_from_records", "is_due",
           "payload_held",
           "payload_per_row"]

EVENT_TIME_TOLERANCE = 1e-12


class PayloadChange(Protocol):
    """Anything with a time ``t`` (s) and the ``payload`` held from then on (None: released),
    e.g. ``afsmc.sim.simulate.PayloadEvent``."""

    @property
    def t(self) -> float: ...

    @property
    def payload(self) -> Any: ...


class _Change:
    __slots__ = ("payload", "t")

    def __init__(self, t: float, payload: Payload | None) -> None:
        self.t, self.payload = t, payload


def is_due(t_event: float, t_k: float) -> bool:
    """Does an event at ``t_event`` (s) apply at the control step at ``t_k`` (s), before that
    step's observation? The rule the runner, the compiled engine, the log and the validator
    share."""
    return t_event <= t_k + EVENT_TIME_TOLERANCE


def payload_held(t: float, payload0: Payload | None,
                 events: Iterable[PayloadChange]) -> Payload | None:
    """The payload held at time ``t`` (s): ``payload0`` changed by every event due by then."""
    held = payload0
    for ev in sorted(events, key=lambda e: e.t):
        if is_due(ev.t, t):
            held = ev.payload
    return held


def payload_per_row(times: np.ndarray, payload0: Payload | None,
                    events: Iterable[PayloadChange]) -> list[Payload | None]:
    """``payload_held`` at each of ``times`` (N,) (s, increasing), in one pass."""
    changes = sorted(events, key=lambda e: e.t)
    held, current, i = [], payload0, 0
    for t in np.asarray(times, dtype=float).tolist():
        while i < len(changes) and is_due(changes[i].t, t):
            current = changes[i].payload
            i += 1
        held.append(current)
    return held


def changes_from_records(records: Sequence[object], *, payload=Payload) -> list[PayloadChange]:
    """The payload changes among a run's event records (``EventRecord``: kind "grasp" with
    data mass and offset, or "release"); ``payload(mass, offset)`` makes each grasp's."""
    out: list[PayloadChange] = []
    for ev in records:
        kind, data = getattr(ev, "kind", ""), getattr(ev, "data", {}) or {}
        if kind == "grasp":
            out.append(_Change(float(ev.t), payload(float(data["mass"]),  # type: ignore[attr-defined]
                                                    tuple(data["offset"]))))
        elif kind == "release":
            out.append(_Change(float(ev.t), None))  # type: ignore[attr-defined]
    return out
