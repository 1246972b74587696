"""RunResult: everything a run recorded, as labelled arrays. Logging, metrics and plots read it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ORIENTATION_SERIES", "SERIES", "EventRecord", "RunResult"]

#: The (N, 2) series every result holds, with units.
SERIES = {
    "q": "rad",
    "qd": "rad/s",
    "x": "m",
    "x_des": "m",
    "xd": "m/s",
    "xd_des": "m/s",
    "e": "m",
    "s": "m/s",
    "F": "N",
    "tau": "N m",
    "tau_ext": "N m",
    "F_ext": "N",
}

#: The (N, 4) series of a pose or pointing task: the tool's measured and desired orientation,
#: quaternions (w, x, y, z), world frame (``afsmc.sim.tool_orientation``).
ORIENTATION_SERIES = {
    "orientation": "",
    "orientation_des": "",
}


@dataclass(frozen=True)
class EventRecord:
    """Something that happened during a run: a payload event, a warning, the end status."""

    t: float
    step: int
    kind: str  # "grasp" | "release" | "warning" | "status"
    message: str
    level: str = "info"  # "info" | "warning" | "error"
    data: dict[str, object] = field(default_factory=dict)  # e.g. a grasp's mass and offset


@dataclass
class RunResult:
    """A closed-loop run.

    Row k of every (N, 2) series holds the state at t[k] (``q``, ``qd``, ``x``: the true tool
    point, ``xd``), the reference at t[k], and the torque ``tau`` (N m, as applied, after limits)
    and external generalized force ``tau_ext`` held over [t[k], t[k] + dt]. ``e = x - x_des``.
    ``F`` is the controller's task-space force, ``F_ext = -T_dX`` the force acting at the tip,
    ``s`` the sliding variable, ``terms`` the law's named terms (each (N, 2)), ``state`` the
    adaptive state (N, n) *used* at step k, labelled by ``state_labels``.
    ``status`` is "ok", "failed" (diverged; ``message`` says why) or "interrupted".
    """

    name: str
    controller: str
    dt: float
    t: np.ndarray
    series: dict[str, np.ndarray]
    terms: dict[str, np.ndarray]
    state: np.ndarray
    state_labels: tuple[str, ...]
    status: str = "ok"
    message: str = ""
    events: list[EventRecord] = field(default_factory=list)
    info: dict[str, object] = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        series = self.__dict__.get("series", {})
        if name in series:
            return series[name]
        raise AttributeError(name)

    @property
    def steps(self) -> int:
        return len(self.t)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def truncated(self, n: int) -> RunResult:
        """The first n rows (a run that ended early keeps what it recorded)."""
        return RunResult(
            self.name,
            self.controller,
            self.dt,
            self.t[:n].copy(),
            {k: v[:n].copy() for k, v in self.series.items()},
            {k: v[:n].copy() for k, v in self.terms.items()},
            self.state[:n].copy(),
            self.state_labels,
            self.status,
            self.message,
            list(self.events),
            dict(self.info),
        )
