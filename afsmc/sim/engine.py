"""The compiled engine's driver: ``run_members`` runs B members on the compiled loop
(``afsmc.sim.compiled_loop.step_members``, whose docstring gives the order of a step) chunk by
chunk; between chunks Python applies the payload events, reports progress, hands the rows'
accumulators their steps (``on_chunk``) and sees Ctrl-C; at the end each member's record
becomes a ``RunResult`` as the readable loop gives it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from afsmc.arm import two_link_kernels as TL
from afsmc.control import kernels as LK
from afsmc.sim.compiled_loop import FAILURES, INTEGRATORS, RUNNING, step_members
from afsmc.sim.events import EVENT_TIME_TOLERANCE
from afsmc.sim.members import Member, MemberModels, stack_unique
from afsmc.sim.outcome import CHUNK, LATE_INTERRUPT, due, event_record, member_result
from afsmc.sim.result import EventRecord, RunResult
from afsmc.sim.tool_orientation import quats_of

__all__ = ["CHUNK", "INTEGRATORS", "Member", "run_members"]


def run_members(models: MemberModels, members: Sequence[Member], *, dt: float, n: int,
                full: bool = True, progress: Callable[[int, int], None] | None = None,
                info: dict[str, object] | None = None,
                on_chunk: Callable[[int, int, np.ndarray, np.ndarray, np.ndarray], None]
                | None = None, interrupt: threading.Event | None = None) -> list[RunResult]:
    """Run every member for n control steps on ``models``; one RunResult per member, as the
    readable loop gives it (``full=False``: only x and tau are recorded, for metrics: series
    x, x_des, e, tau). ``on_chunk(k0, k1, light, status, kept)``: each chunk's x, tau
    (``light[k - k0, b]``) handed over instead, no series kept (``sim.batch_metrics``).
    ``interrupt``: set, it ends the run after the chunk as a Ctrl-C would (a thread of
    ``afsmc.sim.threads`` sees no Ctrl-C of its own)."""
    B, ch = len(members), models.chain
    nj, m = ch.n, members[0].law.m  # the law's task: the chain's axes, a pose's 6, a pointing's 5
    t = np.arange(n) * dt
    packs = []
    for mb in members:
        mb.law.reset()
        packs.append(LK.pack(mb.law))
    code = np.array([p[0] for p in packs], dtype=np.int64)
    par = np.zeros((B, max(len(p[1]) for p in packs)))
    nst = [len(p[2]) for p in packs]
    state = np.zeros((B, max(1, max(nst))))
    for b, (_, pb, sb) in enumerate(packs):
        par[b, :len(pb)], state[b, :len(sb)] = pb, sb
    closed = models.closed_form
    nominals: list[Any] = [mb.law.nominal for mb in members]
    npar = np.zeros((B, TL.SIZE))
    if closed:  # the paper arm's nominal parameters (TwoLinkNominal)
        for b, nominal in enumerate(nominals):
            TL.pack(npar[b], nominal.params, nominal.payload)
    ref, ri = stack_unique([mb.x_ref for mb in members], (n, 3 * m))
    fext, fi = stack_unique([mb.F_ext for mb in members], (n, m))
    noise, ni = stack_unique([mb.noise for mb in members], (n, 2 * m + 2 * nj))
    frames, wi = stack_unique([mb.frames for mb in members], (n, 9))  # a pose's R_d
    arr_i = np.array(list(zip(ri, fi, ni, wi, strict=True)), dtype=np.int64)
    substeps = members[0].substeps
    if any(mb.substeps != substeps for mb in members):
        raise ValueError("run_members: the members of a batch take one substeps")
    quant = np.array([mb.quantization for mb in members], dtype=float).reshape(B, 2)
    fk = np.array([mb.nominal_fk for mb in members])
    delay = np.array([mb.control_delay for mb in members], dtype=np.int64)
    in_flight = np.zeros((B, max(1, int(delay.max())), nj))
    lim = np.array([np.full(nj, np.inf) if mb.torque_limit is None else mb.torque_limit
                    for mb in members], dtype=float)
    max_error = np.array([mb.max_error for mb in members], dtype=float)
    max_torque = np.array([mb.max_torque for mb in members], dtype=float)
    status = np.full(B, RUNNING, dtype=np.int64)
    kept, value = np.zeros(B, dtype=np.int64), np.zeros(B)
    N = n if full else 0
    rec_j, rec_t = np.zeros((B, N, 5 * nj)), np.zeros((B, N, 4 * m))
    rec_terms, rstate = np.zeros((B, N, 3, m)), np.zeros((B, N, state.shape[1]))
    rsigma = np.full((B, N), np.nan)
    rec_R = np.zeros((B, N if m > 3 else 0, 9))  # a pose's or pointing task's tool, per step
    reg = np.zeros((B, 2), dtype=np.int64)
    # one chunk, time-major (a step's writes together): copied into whole, or to on_chunk
    light = np.zeros((0 if full else min(n, CHUNK), B, m + nj))
    whole = np.zeros((0 if full or on_chunk is not None else n, B, m + nj))
    logs: list[list[EventRecord]] = [[] for _ in range(B)]
    pending = [sorted(mb.events, key=lambda ev: ev.t) for mb in members]
    models.reset([(mb.q0, mb.qd0) for mb in members])
    mt, dtr, mn, dn = models.true_model, models.true_data, models.nominal_model, models.nominal_data
    integ = INTEGRATORS[int(mt.opt.integrator)]
    axes = np.array(ch.axes + {6: (3, 4, 5), 5: (6, 7)}.get(m, ()), dtype=np.int64)
    axq = np.array([np.eye(3).ravel() if mb.axis_frame is None else mb.axis_frame.ravel()
                    for mb in members])  # a pointed axis's Q per member, row-major
    k, interrupted = 0, False
    try:
        while k < n and (status == RUNNING).any():
            for b in range(B):
                while pending[b] and due(pending[b][0], t[k]) and status[b] == RUNNING:
                    ev = pending[b].pop(0)
                    models.set_payload(b, ev.payload, nominal=ev.update_nominal)
                    if closed and ev.update_nominal:
                        TL.pack(npar[b], nominals[b].params, ev.payload)
                    logs[b].append(event_record(ev, t[k], k))
            stop = min([n, k + CHUNK] + [_step_of(p[0].t, t) for b, p in enumerate(pending)
                                         if p and status[b] == RUNNING])
            k0 = k
            k = step_members(
                mt._address, dtr._address, mn._address, dn._address, k, max(stop, k + 1), n,
                integ, substeps, ch.tool_kind == "site", closed, axes, models.layout,
                models.tools, models.roots, models.sensors, models.gear, dtr.qpos, dtr.qvel,
                dtr.ctrl, dtr.qfrc_applied, dtr.sensordata, dtr.site_xpos, dtr.xpos, dtr.cdof,
                dtr.subtree_com, dn.qpos, dn.qvel, dn.qfrc_bias, dn.site_xpos, dn.xpos,
                dn.cdof, dn.cdof_dot, dn.cvel, dn.subtree_com, npar, code, par, state, ref,
                fext, noise, arr_i, quant, fk, delay, in_flight, lim, max_error, max_torque,
                status, kept, value, full, rec_j, rec_t, rec_terms, rstate, rsigma, reg,
                light, _rows9(dtr.site_xmat if ch.tool_kind == "site" else dtr.xmat),
                _rows9(dn.site_xmat if ch.tool_kind == "site" else dn.xmat),
                frames.reshape(-1, 9), axq, rec_R)
            if on_chunk is not None:
                on_chunk(k0, k, light, status, kept)
            elif not full:
                whole[k0:k] = light[:k - k0]
            if progress is not None:
                progress(min(k, n), n)
            if interrupt is not None and interrupt.is_set():  # a Ctrl-C on the main thread
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        interrupted = True
    out = []
    for b, mb in enumerate(members):
        res = member_result(
            b, mb, t=t, dt=dt, k=k, code=int(status[b]), kept=int(kept[b]),
            value=float(value[b]), failures=FAILURES, regularised=(int(reg[b, 0]),
                                                                   int(reg[b, 1])),
            rec_j=rec_j[b] if full else None, rec_t=rec_t[b] if full else None,
            rec_terms=rec_terms[b] if full else None, rstate=rstate[b] if full else None,
            sigma=rsigma[b] if full else None, light=None if full or on_chunk else whole[:, b],
            ref=ref[ri[b]], fext=fext[fi[b]], log=logs[b], final_state=state[b, :nst[b]],
            info={**(info or {}), "substeps": substeps,
                  "feedback": "nominal_fk" if mb.nominal_fk else "sensor"})
        if full and m > 3:  # the measured and desired orientations (ORIENTATION_SERIES)
            res.series.update(orientation=quats_of(rec_R[b, :res.steps]),
                              orientation_des=quats_of(mb.frames[:res.steps]))
        out.append(res)
    if interrupted and not any(r.status == "interrupted" for r in out):
        # the Ctrl-C landed after the last member had finished (Python raises it only once
        # the compiled chunk returns): every run is complete, but the caller must still learn
        # of it, or a sweep would go on as if nothing had been pressed
        for r in out:
            r.info[LATE_INTERRUPT] = True
    return out


def _rows9(mat: np.ndarray) -> np.ndarray:
    """A (k, 9) view of MuJoCo's row-major orientations (k >= 1: an empty model's is given a
    row the engine never reads)."""
    return mat.reshape(-1, 9) if mat.size else np.zeros((1, 9))


def _step_of(t_ev: float, t: np.ndarray) -> int:
    """The first control step at which an event at t_ev is due (``outcome.due``)."""
    return int(np.searchsorted(t + EVENT_TIME_TOLERANCE, t_ev, side="left"))
