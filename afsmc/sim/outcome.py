"""What both loops (the readable runner and the compiled engine) say about a run, written once:
payload events and their records, the failure messages, and the RunResult they assemble."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from afsmc.arm.estimate import Payload3
from afsmc.arm.params import Payload
from afsmc.sim.events import is_due
from afsmc.sim.result import EventRecord, RunResult

#: ``result.info`` key: a Ctrl-C arrived after the run had finished (a compiled chunk returns
#: before Python raises it; see ``afsmc.sim.engine.run_members``)
LATE_INTERRUPT = "interrupted_after_finish"
#: control steps per call of the compiled engine (Ctrl-C, progress and events between)
CHUNK = 4096

__all__ = [
    "CHUNK",
    "LATE_INTERRUPT",
    "PayloadEvent",
    "assemble_result",
    "due",
    "event_record",
    "failure_message",
    "member_outcome",
    "member_result",
]



@dataclass(frozen=True)
class PayloadEvent:
    """At time ``t`` (s) grasp ``payload`` (or release, payload None).

    ``update_nominal``: also tell the controller's nominal model (default: it does not know).
    """

    t: float
    payload: Payload | Payload3 | None
    update_nominal: bool = False

    @property
    def kind(self) -> str:
        return "grasp" if self.payload is not None else "release"

    def describe(self) -> str:
        if self.payload is None:
            return "release payload"
        return (f"grasp {self.payload.describe()}"
                + (" (nominal model updated)" if self.update_nominal else ""))


def due(ev: PayloadEvent, t_k: float) -> bool:
    """Is the event applied at (before the observation of) the control step at t_k?"""
    return is_due(ev.t, t_k)


def event_record(ev: PayloadEvent, t_k: float, k: int) -> EventRecord:
    data = {} if ev.payload is None else {"mass": ev.payload.mass,
                                          "offset": list(ev.payload.offset)}
    return EventRecord(float(t_k), k, ev.kind, ev.describe(), data=data)


def failure_message(kind: str, t_k: float, value: float = float("nan"), *,
                    max_torque: float = 0.0, max_error: float = 0.0, detail: str = "") -> str:
    """The message of a run that ended at t_k: ``kind`` is one of non-finite state, singular,
    non-finite torque, unbounded torque, tracking error, interrupted, numerical."""
    if kind == "non-finite state":
        return f"non-finite state at t = {t_k:.4f} s"
    if kind == "singular":
        return (f"singular configuration at t = {t_k:.4f} s: "
                f"{detail or f'Jacobian is singular (|det J| = {abs(value):.3g})'}")
    if kind == "non-finite torque":
        return f"non-finite torque at t = {t_k:.4f} s"
    if kind == "unbounded torque":
        return (f"unbounded torque |tau| = {value:.3g} N m > {max_torque:g} N m at "
                f"t = {t_k:.4f} s (near the singularity?)")
    if kind == "tracking error":
        return (f"tracking error {value:.3g} m exceeds {max_error:g} m at t = {t_k:.4f} s: "
                "the arm left the path")
    if kind == "interrupted":
        return f"interrupted at t = {t_k:.4f} s"
    return f"numerical failure at t = {t_k:.4f} s: {detail}"


def member_outcome(code: int, *, t: np.ndarray, k: int, kept: int, value: float,
                   failures: tuple[str, ...], max_torque: float, max_error: float
                   ) -> tuple[str, int, str]:
    """(status, rows kept, message) of a compiled loop's member from its status ``code``
    (-1: still running, so Ctrl-C between chunks; 0: ok; else the index of its failure in
    ``failures``), the step ``k`` reached, the rows ``kept`` and the failure's ``value``."""
    n = len(t)
    if code == -1:
        keep = min(k, n)
        return "interrupted", keep, failure_message("interrupted", float(t[min(keep, n - 1)]))
    if code == 0:
        return "ok", n, ""
    return "failed", kept, failure_message(failures[code], float(t[kept]), value,
                                           max_torque=max_torque, max_error=max_error)


def assemble_result(*, name: str, controller: str, dt: float, t: np.ndarray,
                    series: dict[str, np.ndarray], terms: dict[str, np.ndarray],
                    state: np.ndarray, state_labels: tuple[str, ...], status: str,
                    message: str, events: list[EventRecord], kept: int,
                    info: dict[str, object]) -> RunResult:
    """The RunResult of a run that recorded ``kept`` rows: e = x - x_des (14) in bulk, the
    status record appended, the rows after ``kept`` dropped."""
    n = len(t)
    series["e"][:kept] = series["x"][:kept] - series["x_des"][:kept]
    level = "info" if status == "ok" else "error"
    events.append(EventRecord(float(t[min(kept, n - 1)]), kept, "status",
                              f"{status}: {message}" if message else status, level))
    result = RunResult(name=name, controller=controller, dt=dt, t=t, series=series,
                       terms=terms, state=state, state_labels=state_labels, status=status,
                       message=message, events=events, info=info)
    return result if kept == n else result.truncated(kept)


def member_result(b: int, mb: Any, *, t: np.ndarray, dt: float, k: int, code: int, kept: int,
                  value: float, failures: tuple[str, ...], regularised: tuple[int, int],
                  rec_j, rec_t, rec_terms, rstate, sigma, light, ref: np.ndarray,
                  fext: np.ndarray, log: list[EventRecord], final_state: np.ndarray,
                  info: dict[str, object]) -> RunResult:
    """The RunResult of member ``b`` (a ``engine.Member``) of a compiled run, as the readable
    loop gives it: from its full record (``rec_j`` (N, 5n): q, qd, tau, tau_ext, null;
    ``rec_t`` (N, 4m): x, xd, s, F; ``rec_terms``, ``rstate``, ``sigma``) or, for a
    metrics-only run, from ``light`` (N, m + n): x and tau. ``regularised``: (steps where
    M_x was regularised, the first of them). Neither (``light`` None too): no series, only
    the outcome (the engine's ``on_chunk`` took the steps)."""
    law, n = mb.law, len(t)
    st, keep, message = member_outcome(code, t=t, k=k, kept=kept, value=value,
                                       failures=failures, max_torque=mb.max_torque,
                                       max_error=mb.max_error)
    m = ref.shape[1] // 3
    if regularised[0]:
        k0 = regularised[1]
        log.append(EventRecord(float(t[k0]), k0, "warning", "M_x regularised: J M^-1 J^T has "
                               f"a singular value below {law.rcond:g} x its largest (near a "
                               "singular pose)", "warning"))
        log.sort(key=lambda ev: ev.step)
    if rec_j is not None:
        nj = rec_j.shape[1] // 5
        J, T = rec_j, rec_t
        series = {"q": J[:, 0:nj], "qd": J[:, nj:2 * nj], "tau": J[:, 2 * nj:3 * nj],
                  "tau_ext": J[:, 3 * nj:4 * nj], "x": T[:, 0:m], "xd": T[:, m:2 * m],
                  "s": T[:, 2 * m:3 * m], "F": T[:, 3 * m:4 * m],
                  "xd_des": ref[:, m:2 * m].copy(), "F_ext": fext.copy()}
        series = {key: np.ascontiguousarray(v) for key, v in series.items()}
        terms = {key: np.ascontiguousarray(rec_terms[:, i]) for i, key in
                 enumerate(law.term_names)}
        if nj > m:
            terms["nullspace"] = np.ascontiguousarray(J[:, 4 * nj:5 * nj])
        st_rows = np.ascontiguousarray(rstate[:, :len(final_state)])
        sig = sigma[:max(keep, 1)]
        if np.isfinite(sig).any():  # a model that measures its conditioning (readable loop)
            info.update(regularised_steps=regularised[0], sigma_min=float(np.nanmin(sig)))
    elif light is not None:
        series = {"x": light[:, 0:m].copy(), "tau": light[:, m:].copy()}
        terms, st_rows = {}, np.zeros((n, len(final_state)))
        info["record"] = "metrics"
    else:  # no series: the row's metrics were accumulated as the run went
        nj = len(mb.q0)
        series, terms = {"x": np.zeros((0, m)), "tau": np.zeros((0, nj))}, {}
        st_rows, ref = np.zeros((0, len(final_state))), ref[:0]
        info["record"] = "none"
    series["x_des"], series["e"] = ref[:, 0:m].copy(), np.zeros((len(ref), m))
    law.state = final_state.copy()  # where the readable loop leaves the law
    info = {**info, "engine": "compiled"}
    return assemble_result(name=mb.name, controller=law.name, dt=dt, t=t, series=series,
                           terms=terms, state=st_rows, state_labels=law.state_labels,
                           status=st, message=message, events=log, kept=keep, info=info)
