"""The compiled closed loop: B arms in one MuJoCo model, stepped together from one numba loop.

``run_members`` runs the same control loop as ``simulate.simulate`` (read its docstring for the
order of a step) for B members at once, B = 1 for a single run. Per control step k:

1. ``mj_step1`` (all members): the position and velocity stages and the tip sensors at state
   k, exactly what the readable loop's ``mj_forward`` after the previous step computed;
2. for each running member: observe (plus sensor noise, or the nominal kinematics), the law's
   kernel (``afsmc.control.kernels``), limits, tau_ext = J_true^T F_ext with J_true from
   MuJoCo's ``cdof`` (``mj_jac``'s own arithmetic, O(1) per member), the checks, and ctrl /
   qfrc_applied;
3. ``mj_forwardSkip(VEL)`` + ``mj_checkAcc`` + ``mj_RungeKutta(4)`` (all members): the rest of
   ``mj_step``, cut where the controller needs the state, so one forward pass per step.

A member that fails stops alone: its status, step and value are kept, its ctrl, qfrc_applied
and qvel are set to 0 (a free double pendulum stays finite), and nothing it computed reaches
MuJoCo, so the others go on as if it were not there. The loop runs in chunks of steps; between
chunks Python applies payload events, reports progress and sees Ctrl-C.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numba as nb
import numpy as np

from afsmc.arm import two_link_kernels as TL
from afsmc.arm.numpy_math import fma
from afsmc.arm.params import Payload
from afsmc.control import kernels as K
from afsmc.control.base import TaskSpaceController
from afsmc.sim import mujoco_c as mjc
from afsmc.sim.outcome import (
    CHUNK,
    LATE_INTERRUPT,
    PayloadEvent,
    assemble_result,
    due,
    event_record,
    member_outcome,
)
from afsmc.sim.result import SERIES, RunResult

__all__ = ["CHUNK", "Member", "run_members"]

RUNNING, OK = -1, 0
FAILURES = ("", "non-finite state", "singular", "non-finite torque", "unbounded torque",
            "tracking error")
# layout columns: per-member indices into the model
QPOS, DOF, ACT, SITE, ROOT, POS, VEL = range(7)
# the full record, per step: q, qd, x, xd, s, F, tau, tau_ext (2 each)
REC = ("q", "qd", "x", "xd", "s", "F", "tau", "tau_ext")


@dataclass
class Member:
    """One run of a batch, as plain values (the arguments of ``simulate.simulate``)."""

    controller: TaskSpaceController
    x_ref: np.ndarray  # (N, 6): x_des, xd_des, xdd_des
    F_ext: np.ndarray  # (N, 2)
    noise: np.ndarray | None  # (N, 8): [x, xd, q, qd] noise, or None
    q0: np.ndarray
    qd0: np.ndarray
    torque_limit: np.ndarray | None
    feedback: str
    events: tuple[PayloadEvent, ...]
    max_error: float
    max_torque: float
    name: str


@nb.njit(cache=True)
def _run(ma, da, k0, k1, n, substeps, qpos, qvel, ctrl, qfrc, sens, cdof, subtree_com,
         site_xpos, lay, arr_i, code, npar, par, state, nst, ref, fext, noise, lim, max_error,
         max_torque, status, kept, value, full, rec, terms, rstate, light):
    """Steps k0 .. k1-1 of every running member; returns the first step not run."""
    B = code.shape[0]
    e, row = np.zeros(2), np.zeros(16)  # row: where a metrics-only run's record goes
    term = np.zeros((3, 2))
    # the law kernel's arguments and scratch (n = m = 2: no null space)
    q, qd, x, xd = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    J, Mx, Hx, none = np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(2), np.zeros((2, 2))
    F, tau, s, null, Mv, h = (np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2),
                              np.zeros(2), np.zeros(2))
    lv, psi = np.zeros((6, 2)), np.zeros((2, K.MAX_RULES))
    rate = np.zeros(max(K.MAX_RULES, state.shape[1]))
    for k in range(k0, k1):
        mjc.mj_step1(ma, da)
        running = False
        for b in range(B):
            if status[b] != RUNNING:
                continue
            p0, v0, a0 = lay[b, QPOS], lay[b, DOF], lay[b, ACT]
            q1, q2, qd1, qd2 = qpos[p0], qpos[p0 + 1], qvel[v0], qvel[v0 + 1]
            fail = 0
            if not np.isfinite(q1 + q2 + qd1 + qd2):
                fail = 1
            else:
                pa, va = lay[b, POS], lay[b, VEL]
                x1, x2, xd1, xd2 = sens[pa], sens[pa + 2], sens[va], sens[va + 2]
                r = ref[arr_i[b, 0], k]
                ex, ey = x1 - r[0], x2 - r[1]
                rw = rec[b, k] if full else row
                if full:
                    rw[0], rw[1], rw[2], rw[3] = q1, q2, qd1, qd2
                    rw[4], rw[5], rw[6], rw[7] = x1, x2, xd1, xd2
                    for i in range(nst[b]):
                        rstate[b, k, i] = state[b, i]
                else:
                    light[k, b, 0], light[k, b, 1] = x1, x2
                if arr_i[b, 2] >= 0:
                    w = noise[arr_i[b, 2], k]
                    x1, x2, xd1, xd2 = x1 + w[0], x2 + w[1], xd1 + w[2], xd2 + w[3]
                    q1, q2, qd1, qd2 = q1 + w[4], q2 + w[5], qd1 + w[6], qd2 + w[7]
                if arr_i[b, 3] == 1:
                    x1, x2, xd1, xd2 = TL.nominal_tip(npar[b], q1, q2, qd1, qd2)
                det, J[0, 0], J[0, 1], J[1, 0], J[1, 1], Mx[0, 0], Mx[0, 1], Mx[1, 1], \
                    Hx[0], Hx[1] = TL.task_space_model(npar[b], q1, q2, qd1, qd2)
                if not abs(det) > npar[b, TL.SINGULAR] * math.hypot(J[0, 0], J[1, 0]) * \
                        math.hypot(J[0, 1], J[1, 1]):
                    fail = 2
                    value[b] = det
                else:
                    Mx[1, 0] = Mx[0, 1]
                    q[0], q[1], qd[0], qd[1] = q1, q2, qd1, qd2
                    x[0], x[1], xd[0], xd[1] = x1, x2, xd1, xd2
                    K.law_step(code[b], par[b], state[b], q, qd, x, xd, r, J, Mx, Hx, none, Mv,
                               h, F, tau, s, term, null, lv, psi, rate)
                    t1, t2 = tau[0], tau[1]
                    if t1 < -lim[b, 0]:
                        t1 = -lim[b, 0]
                    elif t1 > lim[b, 0]:
                        t1 = lim[b, 0]
                    if t2 < -lim[b, 1]:
                        t2 = -lim[b, 1]
                    elif t2 > lim[b, 1]:
                        t2 = lim[b, 1]
                    # J_true of the tool site from cdof, as mj_jacSite computes it
                    site, root = lay[b, SITE], lay[b, ROOT]
                    o0 = site_xpos[site, 0] - subtree_com[root, 0]
                    o1 = site_xpos[site, 1] - subtree_com[root, 1]
                    o2 = site_xpos[site, 2] - subtree_com[root, 2]
                    f = fext[arr_i[b, 1], k]
                    for j in range(2):
                        cd = cdof[v0 + j]
                        jx = cd[3] + (cd[1] * o2 - cd[2] * o1)
                        jz = cd[5] + (cd[0] * o1 - cd[1] * o0)
                        e[j] = fma(jz, f[1], jx * f[0])  # jacp[XZ].T @ F_ext
                    if full:
                        rw[8], rw[9], rw[10], rw[11] = s[0], s[1], F[0], F[1]
                        rw[12], rw[13], rw[14], rw[15] = t1, t2, e[0], e[1]
                        for i in range(3):
                            terms[b, k, i, 0], terms[b, k, i, 1] = term[i, 0], term[i, 1]
                    else:
                        light[k, b, 2], light[k, b, 3] = t1, t2
                    tau_max = max(abs(tau[0]), abs(tau[1]))
                    if not np.isfinite(tau[0] + tau[1] + F[0] + F[1]):
                        fail = 3
                    elif tau_max > max_torque[b]:
                        fail = 4
                        value[b] = tau_max
                    elif math.hypot(ex, ey) > max_error[b]:
                        fail = 5
                        value[b] = math.hypot(ex, ey)
                    elif k == n - 1:
                        status[b], kept[b] = OK, n
                    else:
                        ctrl[a0], ctrl[a0 + 1] = t1, t2
                        qfrc[v0], qfrc[v0 + 1] = e[0], e[1]
                        running = True
            if fail:
                status[b], kept[b] = fail, k
                ctrl[a0], ctrl[a0 + 1] = 0.0, 0.0
                qfrc[v0], qfrc[v0 + 1] = 0.0, 0.0
                qvel[v0], qvel[v0 + 1] = 0.0, 0.0
        if not running:
            return k + 1
        mjc.mj_forwardSkip(ma, da, mjc.MJSTAGE_VEL, 0)
        mjc.mj_checkAcc(ma, da)
        mjc.mj_RungeKutta(ma, da, 4)
        for _ in range(substeps - 1):
            mjc.mj_step(ma, da)
    return k1


def _unique(arrays: list[np.ndarray | None], shape: tuple[int, ...]):
    """Stack the distinct arrays once: (stack, index per member, -1 for None)."""
    seen: dict[bytes, int] = {}
    stack: list[np.ndarray] = []
    index: list[int] = []
    for a in arrays:
        if a is None:
            index.append(-1)
            continue
        a = np.ascontiguousarray(a, dtype=float)
        key = a.tobytes()
        if key not in seen:
            seen[key] = len(stack)
            stack.append(a)
        index.append(seen[key])
    return (np.stack(stack) if stack else np.zeros((1, *shape))), index


def run_members(model: mujoco.MjModel, data: mujoco.MjData, layout: np.ndarray,
                members: Sequence[Member], *, dt: float, n: int, substeps: int = 1,
                full: bool = True, set_payload: Callable[[int, Payload | None], None],
                commit_payloads: Callable[[], None] = lambda: None,
                progress: Callable[[int, int], None] | None = None,
                info: dict[str, object] | None = None) -> list[RunResult]:
    """Run every member for n control steps; returns one RunResult per member.

    layout (B, 7) int: per member qpos and dof address, first actuator, tool site, its root
    body, tip_pos and tip_vel sensor addresses. ``set_payload(b, payload)`` edits member b's
    body in the model; ``commit_payloads()`` then recomputes the model's constants (called once
    per step with events). ``full``: record every series, term and state (a RunResult as the
    readable loop gives); otherwise only x and tau (series x, x_des, e, tau: for metrics).
    """
    B = len(members)
    t = np.arange(n) * dt
    for m in members:
        m.controller.reset()
    packs = [K.pack(m.controller) for m in members]
    npar = np.zeros((B, TL.SIZE))
    nominals: list[Any] = [m.controller.nominal for m in members]  # TwoLinkNominal each
    for b, nominal in enumerate(nominals):
        TL.pack(npar[b], nominal.params, nominal.payload)
    code = np.array([p[0] for p in packs], dtype=np.int64)
    par = np.zeros((B, max(len(p[1]) for p in packs)))
    nst = np.array([len(p[2]) for p in packs], dtype=np.int64)
    state = np.zeros((B, max(1, int(nst.max()))))
    for b, (_, pb, sb) in enumerate(packs):
        par[b, :len(pb)], state[b, :len(sb)] = pb, sb
    ref, ri = _unique([m.x_ref for m in members], (n, 6))
    fext, fi = _unique([m.F_ext for m in members], (n, 2))
    noise, ni = _unique([m.noise for m in members], (n, 8))
    fb = [1 if m.feedback == "nominal_fk" else 0 for m in members]
    arr_i = np.array(list(zip(ri, fi, ni, fb, strict=True)), dtype=np.int64)
    lim = np.array([np.full(2, np.inf) if m.torque_limit is None else m.torque_limit
                    for m in members], dtype=float)
    max_error = np.array([m.max_error for m in members], dtype=float)
    max_torque = np.array([m.max_torque for m in members], dtype=float)
    status = np.full(B, RUNNING, dtype=np.int64)
    kept = np.zeros(B, dtype=np.int64)
    value = np.zeros(B)
    S = state.shape[1]
    rec = np.zeros((B, n if full else 0, 16))
    terms = np.zeros((B, n if full else 0, 3, 2))
    rstate = np.zeros((B, n if full else 0, S))
    light = np.zeros((0 if full else n, B, 4))  # time-major: one step's writes together
    logs: list[list] = [[] for _ in range(B)]
    pending = [sorted(m.events, key=lambda ev: ev.t) for m in members]
    lay = np.ascontiguousarray(layout, dtype=np.int64)

    mujoco.mj_resetData(model, data)
    for b, m in enumerate(members):
        p0, v0 = lay[b, QPOS], lay[b, DOF]
        data.qpos[p0:p0 + 2], data.qvel[v0:v0 + 2] = m.q0, m.qd0
    mujoco.mj_forward(model, data)
    d = data
    k, interrupted = 0, False
    try:
        while k < n and (status == RUNNING).any():
            applied = False
            for b in range(B):
                while pending[b] and due(pending[b][0], t[k]) and status[b] == RUNNING:
                    ev = pending[b].pop(0)
                    payload: Any = ev.payload  # the two-link arm's Payload
                    set_payload(b, payload)
                    if ev.update_nominal:
                        TL.pack(npar[b], nominals[b].params, payload)
                    logs[b].append(event_record(ev, t[k], k))
                    applied = True
            if applied:
                commit_payloads()
            stop = min([n, k + CHUNK] + [_step_of(p[0].t, t) for b, p in enumerate(pending)
                                         if p and status[b] == RUNNING])
            stop = max(stop, k + 1)
            k = _run(model._address, d._address, k, stop, n, substeps, d.qpos, d.qvel, d.ctrl,
                     d.qfrc_applied, d.sensordata, d.cdof, d.subtree_com, d.site_xpos, lay,
                     arr_i, code, npar, par, state, nst, ref, fext, noise, lim, max_error,
                     max_torque, status, kept, value, full, rec, terms, rstate, light)
            if progress is not None:
                progress(min(k, n), n)
    except KeyboardInterrupt:
        interrupted = True
    results = [_result(b, members[b], packs[b], t, dt, n, k, interrupted, status, kept, value,
                       full, rec, terms, rstate, light, ref[ri[b]], fext[fi[b]], logs[b],
                       state[b, :nst[b]], dict(info or {})) for b in range(B)]
    if interrupted and not any(r.status == "interrupted" for r in results):
        # the Ctrl-C landed after the last member had finished (Python raises it only once
        # the compiled chunk returns): every run is complete, but the caller must still learn
        # of it, or a sweep would go on as if nothing had been pressed
        for r in results:
            r.info[LATE_INTERRUPT] = True
    return results



def _step_of(t_ev: float, t: np.ndarray) -> int:
    """The first control step at which an event at t_ev is due."""
    return int(np.searchsorted(t + 1e-12, t_ev, side="left"))


def _result(b, m: Member, pack, t, dt, n, k, interrupted, status, kept, value, full, rec,
            terms, rstate, light, ref, fext, log, final_state, info) -> RunResult:
    c = m.controller
    st, keep, message = member_outcome(int(status[b]), t=t, k=k, kept=int(kept[b]),
                                       value=float(value[b]), failures=FAILURES,
                                       max_torque=m.max_torque, max_error=m.max_error)
    if full:
        series = {key: np.zeros((n, 2)) for key in SERIES}
        for i, key in enumerate(REC):
            series[key][:] = rec[b, :, 2 * i:2 * i + 2]
        term_rows = {key: np.ascontiguousarray(terms[b, :, i]) for i, key in
                     enumerate(c.term_names)}
        st_rows = np.ascontiguousarray(rstate[b, :, :len(pack[2])])
    else:  # only what the metrics read
        series = {"x": light[:, b, 0:2].copy(), "tau": light[:, b, 2:4].copy(),
                  "x_des": np.zeros((n, 2)), "e": np.zeros((n, 2))}
        term_rows, st_rows = {}, np.zeros((n, len(pack[2])))
    series["x_des"][:] = ref[:, 0:2]
    if "xd_des" in series:
        series["xd_des"][:], series["F_ext"][:] = ref[:, 2:4], fext
    c.state = final_state.copy()  # where the readable loop leaves the controller
    info = {**info, "engine": "compiled"}
    if not full:
        info["record"] = "metrics"
    return assemble_result(name=m.name, controller=c.name, dt=dt, t=t, series=series,
                           terms=term_rows, state=st_rows, state_labels=c.state_labels,
                           status=st, message=message, events=log, kept=keep, info=info)
