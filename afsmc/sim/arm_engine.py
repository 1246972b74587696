"""The compiled closed loop of any arm: B members stepped together from one numba loop.

``run_arm_members`` runs the loop of ``afsmc.sim.loop.python_loop`` (read its docstring for the
order of a step) for B members: the true arms are B copies in one MuJoCo model (B = 1: the
plant's own model), the nominal models B copies in another (each member its own
mis-estimation). Per control step k:

1. ``mj_step1`` on the true model: positions, velocities, the tool point and J_true
   (``mj_jac``) of every member; the measurement (plus the seeded noise) is written into the
   nominal model's state;
2. of ``mj_fwdPosition`` and ``mj_fwdVelocity`` on the nominal model only the stages that
   form M, its factor, the Jacobians and the bias (``mj_kinematics``, ``mj_comPos``,
   ``mj_makeM``, ``mj_factorM``, ``mj_comVel``, ``mj_rne``: the same numbers, bit for bit,
   at two thirds of the cost), then per member J_hat, dJ_hat/dt
   (``mj_jac``, ``mj_jacDot``); one ``mj_solveM`` gives M^-1 J^T and M^-1 h of every member at
   once (M is block diagonal over the members), one ``mj_mulM`` the posture term's M v;
3. per member: the task-space model (``task_kernels.task_space``), the law's kernel, the
   torque limits, tau_ext = J_true^T F_ext, the checks, ctrl and qfrc_applied;
4. ``mj_forwardSkip(VEL)`` + ``mj_checkAcc`` + the model's integrator on the true model: the
   rest of ``mj_step``, so one forward pass of the plant per step, as the readable loop has.

The plant's arithmetic is MuJoCo's own on the same model, so q, qd follow the readable loop's
to rounding of the controller's arithmetic (``kernels`` says why not to the bit). A member
that fails stops alone (its ctrl, qfrc_applied and qvel set to 0). Between chunks of steps
Python applies the payload events, reports progress and sees Ctrl-C.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numba as nb
import numpy as np

from afsmc.arm import task_kernels as TK
from afsmc.control import kernels as LK
from afsmc.control.base import TaskSpaceController
from afsmc.sim import mujoco_c as mjc
from afsmc.sim.arm_members import MemberModels
from afsmc.sim.events import EVENT_TIME_TOLERANCE
from afsmc.sim.outcome import (
    CHUNK,
    LATE_INTERRUPT,
    PayloadEvent,
    assemble_result,
    event_record,
    member_outcome,
)
from afsmc.sim.result import EventRecord, RunResult

__all__ = ["CHUNK", "INTEGRATORS", "ArmMember", "run_arm_members"]

RUNNING, OK = -1, 0
FAILURES = ("", "non-finite state", "", "non-finite torque", "unbounded torque",
            "tracking error")
_I = mujoco.mjtIntegrator
#: integrator -> how step 4 integrates (the branch of mj_step for it)
INTEGRATORS = {int(_I.mjINT_EULER): 0, int(_I.mjINT_RK4): 1, int(_I.mjINT_IMPLICIT): 2,
               int(_I.mjINT_IMPLICITFAST): 2}
# layout columns per member (B, 5, n): qpos, dof, actuator of the true model; qpos, dof of the
# nominal model. tools (B, 4): true tool id, its body, nominal tool id, its body
QP, DV, AC, NQ, NV = range(5)


@dataclass
class ArmMember:
    """One run of a batch, as plain values (the arguments of the readable loop)."""

    law: TaskSpaceController
    x_ref: np.ndarray  # (N, 3m): x_des, xd_des, xdd_des
    F_ext: np.ndarray  # (N, m)
    noise: np.ndarray | None  # (N, 2m + 2n): x, xd, q, qd noise, or None
    q0: np.ndarray
    qd0: np.ndarray
    torque_limit: np.ndarray | None  # (n,), the motors' ctrlrange included
    events: tuple[PayloadEvent, ...]
    max_error: float
    max_torque: float
    name: str
    substeps: int = 1  # physics steps per control period (the model's step is dt / substeps)
    control_delay: int = 0  # whole control periods between computing a torque and applying it
    quantization: tuple[float, float] = (0.0, 0.0)  # joint_position (rad), tip_position (m)
    nominal_fk: bool = False  # the tool point from the nominal model's kinematics of q


@nb.njit(cache=True)
def _jac(ma, da, jacp, point, body):
    mjc.mj_jac(ma, da, jacp.ctypes.data, 0, point.ctypes.data, body)


@nb.njit(cache=True)
def _run(ma, da, mn, dn, k0, k1, n_steps, integ, substeps, site_kind, axes, lay, tools, gear,
         qpos, qvel, ctrl, qfrc, site_xpos, xpos, nqpos, nqvel, nbias, nsite_xpos, nxpos, code,
         par, state, ref, fext, noise, has_noise, quant, fk, delay, in_flight, lim, max_error,
         max_torque, status, kept, value, full, rec_j, rec_t, rec_terms, rstate, rsigma, reg,
         light):
    """Steps k0 .. k1-1 of every running member; returns the first step not run."""
    B, _, n = lay.shape
    m = axes.shape[0]
    nv_t, nv_n = qvel.shape[0], nqvel.shape[0]
    jt, jn, jdn = np.zeros((3, nv_t)), np.zeros((3, nv_n)), np.zeros((3, nv_n))
    pt = np.zeros(3)
    Y, X = np.zeros((m + 1, nv_n)), np.zeros((m + 1, nv_n))
    V, MV = np.zeros(nv_n), np.zeros(nv_n)
    Jt, J, Jd = np.zeros((B, m, n)), np.zeros((m, n)), np.zeros((B, m, n))
    Jn, xn = np.zeros((B, m, n)), np.zeros((B, m))
    qm, qdm = np.zeros((B, n)), np.zeros((B, n))
    xm, xdm, err = np.zeros((B, m)), np.zeros((B, m)), np.zeros(B)
    MinvJT, Minv_h, h, Mv = np.zeros((n, m)), np.zeros(n), np.zeros(n), np.zeros(n)
    Mx, Hx, Jbar, NT = np.zeros((m, m)), np.zeros(m), np.zeros((n, m)), np.zeros((n, n))
    F, tau, s, null = np.zeros(m), np.zeros(n), np.zeros(m), np.zeros(n)
    terms, te = np.zeros((3, m)), np.zeros(n)
    ws, lv = np.zeros((7, m, m)), np.zeros((6, m))  # the kernels' scratch
    psi, rate = np.zeros((m, max(1, int(par[:, 6].max())))), np.zeros(state.shape[1])
    for k in range(k0, k1):
        mjc.mj_step1(ma, da)
        for b in range(B):  # 1. the measurement
            if status[b] != RUNNING:
                continue
            q, qd = qm[b], qdm[b]
            for j in range(n):
                q[j], qd[j] = qpos[lay[b, QP, j]], qvel[lay[b, DV, j]]
            finite = True
            for j in range(n):
                finite = finite and math.isfinite(q[j]) and math.isfinite(qd[j])
            if not finite:
                status[b], kept[b] = 1, k
                continue
            pt[:] = site_xpos[tools[b, 0]] if site_kind else xpos[tools[b, 0]]
            _jac(ma, da, jt, pt, tools[b, 1])
            for a in range(m):
                xm[b, a] = pt[axes[a]]
                for j in range(n):
                    Jt[b, a, j] = jt[axes[a], lay[b, DV, j]]
            TK.mv(Jt[b], qd, xdm[b])
            r = ref[b, k]
            if full:
                rec_j[b, k, 0:n], rec_j[b, k, n:2 * n] = q, qd
                rec_t[b, k, 0:m], rec_t[b, k, m:2 * m] = xm[b], xdm[b]
                rstate[b, k] = state[b]
            else:
                light[k, b, 0:m] = xm[b]
            e2 = 0.0
            for a in range(m):
                e2 += (xm[b, a] - r[a]) ** 2
            err[b] = math.sqrt(e2)
            if has_noise[b]:
                w = noise[b, k]
                xm[b] += w[0:m]
                xdm[b] += w[m:2 * m]
                q += w[2 * m:2 * m + n]
                qd += w[2 * m + n:2 * m + 2 * n]
            if quant[b, 0] > 0.0:  # encoder steps, after the noise
                for j in range(n):
                    q[j] = np.rint(q[j] / quant[b, 0]) * quant[b, 0]
            if quant[b, 1] > 0.0:
                for a in range(m):
                    xm[b, a] = np.rint(xm[b, a] / quant[b, 1]) * quant[b, 1]
            for j in range(n):
                nqpos[lay[b, NQ, j]], nqvel[lay[b, NV, j]] = q[j], qd[j]
        mjc.mj_kinematics(mn, dn)  # 2. the nominal model at the measured states
        mjc.mj_comPos(mn, dn)
        mjc.mj_makeM(mn, dn)
        mjc.mj_factorM(mn, dn)
        mjc.mj_comVel(mn, dn)
        mjc.mj_rne(mn, dn, 0, nbias.ctypes.data)
        Y[:, :], V[:] = 0.0, 0.0
        for b in range(B):
            if status[b] != RUNNING:
                continue
            pt[:] = nsite_xpos[tools[b, 2]] if site_kind else nxpos[tools[b, 2]]
            for a in range(m):
                xn[b, a] = pt[axes[a]]
            _jac(mn, dn, jn, pt, tools[b, 3])
            mjc.mj_jacDot(mn, dn, jdn.ctypes.data, 0, pt.ctypes.data, tools[b, 3])
            LK.posture_vector(par[b], qm[b], qdm[b], Mv)
            for j in range(n):
                dj = lay[b, NV, j]
                for a in range(m):
                    Jn[b, a, j], Jd[b, a, j] = jn[axes[a], dj], jdn[axes[a], dj]
                    Y[a, dj] = jn[axes[a], dj]
                Y[m, dj] = nbias[dj]
                V[dj] = Mv[j]
        mjc.mj_solveM(mn, dn, X.ctypes.data, Y.ctypes.data, m + 1)
        mjc.mj_mulM(mn, dn, MV.ctypes.data, V.ctypes.data)
        running = False
        for b in range(B):  # 3. the task-space model, the law, the checks
            if status[b] != RUNNING:
                continue
            for j in range(n):
                dj = lay[b, NV, j]
                Minv_h[j], h[j], Mv[j] = X[m, dj], nbias[dj], MV[dj]
                for a in range(m):
                    MinvJT[j, a] = X[a, dj]
            J[:, :] = Jn[b]
            regularised, sigma = TK.task_space(J, Jd[b], MinvJT, Minv_h, qdm[b], par[b, 5], Mx,
                                               Hx, Jbar, NT, ws)
            if regularised:
                if reg[b, 0] == 0:
                    reg[b, 1] = k
                reg[b, 0] += 1
            r = ref[b, k]
            if fk[b]:  # feedback nominal_fk: the controller's own kinematics, never the truth
                xm[b] = xn[b]
                TK.mv(Jn[b], qdm[b], xdm[b])
            LK.law_step(code[b], par[b], state[b], qm[b], qdm[b], xm[b], xdm[b], r, J, Mx,
                        Hx, NT, Mv, h, F, tau, s, terms, null, lv, psi, rate)
            raw_max, finite = 0.0, True
            for j in range(n):
                raw_max = max(raw_max, abs(tau[j]))
                finite = finite and math.isfinite(tau[j])
                tau[j] = min(max(tau[j], -lim[b, j]), lim[b, j]) if tau[j] == tau[j] else tau[j]
            if delay[b] > 0:  # apply the command of step k - d, keep this one for k + d
                slot = k % delay[b]
                for j in range(n):
                    tau[j], in_flight[b, slot, j] = in_flight[b, slot, j], tau[j]
            TK.tmatvec(Jt[b], fext[b, k], te)
            if full:
                rsigma[b, k] = sigma
                rec_t[b, k, 2 * m:3 * m], rec_t[b, k, 3 * m:4 * m] = s, F
                rec_j[b, k, 2 * n:3 * n], rec_j[b, k, 3 * n:4 * n] = tau, te
                rec_j[b, k, 4 * n:5 * n] = null
                rec_terms[b, k] = terms
            else:
                light[k, b, m:m + n] = tau
            fail = 0
            if not finite:
                fail = 3
            elif raw_max > max_torque[b]:
                fail, value[b] = 4, raw_max
            elif err[b] > max_error[b]:
                fail, value[b] = 5, err[b]
            elif k == n_steps - 1:
                status[b], kept[b] = OK, n_steps
            else:
                for j in range(n):
                    ctrl[lay[b, AC, j]] = tau[j] / gear[b, j]
                    qfrc[lay[b, DV, j]] = te[j]
                running = True
            if fail:
                status[b], kept[b] = fail, k
        for b in range(B):
            if status[b] > 0:  # failed: nothing it computed reaches MuJoCo
                for j in range(n):
                    ctrl[lay[b, AC, j]], qfrc[lay[b, DV, j]], qvel[lay[b, DV, j]] = 0.0, 0.0, 0.0
        if not running:
            return k + 1
        mjc.mj_forwardSkip(ma, da, mjc.MJSTAGE_VEL, 0)  # 4. the rest of mj_step
        mjc.mj_checkAcc(ma, da)
        if integ == 1:
            mjc.mj_RungeKutta(ma, da, 4)
        elif integ == 0:
            mjc.mj_Euler(ma, da)
        else:
            mjc.mj_implicit(ma, da)
        for _ in range(substeps - 1):
            mjc.mj_step(ma, da)
    return k1


def _stack(arrays: list[np.ndarray | None], shape: tuple[int, ...]) -> np.ndarray:
    return np.stack([np.zeros(shape) if a is None else np.ascontiguousarray(a, dtype=float)
                     for a in arrays])


def run_arm_members(models: MemberModels, members: Sequence[ArmMember], *, dt: float, n: int,
                    full: bool = True, progress: Callable[[int, int], None] | None = None,
                    info: dict[str, object] | None = None) -> list[RunResult]:
    """Run every member for n control steps on ``models`` (``arm_members``); one RunResult
    per member, as the readable loop gives it (``full=False``: only x and tau are recorded,
    for metrics: series x, x_des, e, tau)."""
    B, ch = len(members), models.chain
    nj, m = ch.n, ch.m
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
    ref = _stack([mb.x_ref for mb in members], (n, 3 * m))
    fext = _stack([mb.F_ext for mb in members], (n, m))
    noise = _stack([mb.noise for mb in members], (n, 2 * m + 2 * nj))
    has_noise = np.array([mb.noise is not None for mb in members])
    substeps = members[0].substeps
    if any(mb.substeps != substeps for mb in members):
        raise ValueError("run_arm_members: the members of a batch take one substeps")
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
    reg = np.zeros((B, 2), dtype=np.int64)
    light = np.zeros((0 if full else n, B, m + nj))
    logs: list[list[EventRecord]] = [[] for _ in range(B)]
    pending = [sorted(mb.events, key=lambda ev: ev.t) for mb in members]
    models.reset([(mb.q0, mb.qd0) for mb in members])
    mt, dt_, mn, dn = models.true_model, models.true_data, models.nominal_model, models.nominal_data
    integ = INTEGRATORS[int(mt.opt.integrator)]
    k, interrupted = 0, False
    try:
        while k < n and (status == RUNNING).any():
            for b in range(B):
                while pending[b] and _step_of(pending[b][0].t, t) <= k and status[b] == RUNNING:
                    ev = pending[b].pop(0)
                    payload: Any = ev.payload  # an arm's Payload3
                    models.set_payload(b, payload, nominal=ev.update_nominal)
                    logs[b].append(event_record(ev, t[k], k))
            stop = min([n, k + CHUNK] + [_step_of(p[0].t, t) for b, p in enumerate(pending)
                                         if p and status[b] == RUNNING])
            k = _run(mt._address, dt_._address, mn._address, dn._address, k, max(stop, k + 1),
                     n, integ, substeps, ch.tool_kind == "site",
                     np.array(ch.axes, dtype=np.int64), models.layout, models.tools,
                     models.gear, dt_.qpos, dt_.qvel, dt_.ctrl, dt_.qfrc_applied, dt_.site_xpos,
                     dt_.xpos, dn.qpos, dn.qvel, dn.qfrc_bias, dn.site_xpos, dn.xpos, code, par,
                     state, ref, fext, noise, has_noise, quant, fk, delay, in_flight, lim,
                     max_error, max_torque, status, kept, value, full, rec_j, rec_t, rec_terms,
                     rstate, rsigma, reg, light)
            if progress is not None:
                progress(min(k, n), n)
    except KeyboardInterrupt:
        interrupted = True
    out = []
    for b, mb in enumerate(members):
        res = _result(b, mb, t, dt, n, k, nj, m, status, kept, value, full, rec_j, rec_t,
                      rec_terms, rstate, rsigma, reg, light, ref[b], fext[b], logs[b],
                      state[b, :nst[b]], {**(info or {}), "arm": models.name,
                                          "joints": ch.joints, "task_axes": ch.axes,
                                          "substeps": substeps, "feedback":
                                          "nominal_fk" if mb.nominal_fk else "sensor"})
        out.append(res)
    if interrupted and not any(r.status == "interrupted" for r in out):
        for r in out:  # Ctrl-C after the last member finished: the caller must still learn it
            r.info[LATE_INTERRUPT] = True
    return out


def _step_of(t_ev: float, t: np.ndarray) -> int:
    """The first control step at which an event at t_ev is due (``events.is_due``)."""
    return int(np.searchsorted(t + EVENT_TIME_TOLERANCE, t_ev, side="left"))


def _result(b, mb: ArmMember, t, dt, n, k, nj, m, status, kept, value, full, rec_j, rec_t,
            rec_terms, rstate, rsigma, reg, light, ref, fext, log, final_state, info
            ) -> RunResult:
    law = mb.law
    st, keep, message = member_outcome(int(status[b]), t=t, k=k, kept=int(kept[b]),
                                       value=float(value[b]), failures=FAILURES,
                                       max_torque=mb.max_torque, max_error=mb.max_error)
    if reg[b, 0]:
        k0 = int(reg[b, 1])
        log.append(EventRecord(float(t[k0]), k0, "warning", "M_x regularised: J M^-1 J^T has "
                               f"a singular value below {law.rcond:g} x its largest (near a "
                               "singular pose)", "warning"))
        log.sort(key=lambda ev: ev.step)
    if full:
        J, T = rec_j[b], rec_t[b]
        series = {"q": J[:, 0:nj], "qd": J[:, nj:2 * nj], "tau": J[:, 2 * nj:3 * nj],
                  "tau_ext": J[:, 3 * nj:4 * nj], "x": T[:, 0:m], "xd": T[:, m:2 * m],
                  "s": T[:, 2 * m:3 * m], "F": T[:, 3 * m:4 * m],
                  "xd_des": ref[:, m:2 * m].copy(), "F_ext": fext.copy()}
        series = {key: np.ascontiguousarray(v) for key, v in series.items()}
        terms = {key: np.ascontiguousarray(rec_terms[b, :, i]) for i, key in
                 enumerate(law.term_names)}
        if nj > m:
            terms["nullspace"] = np.ascontiguousarray(J[:, 4 * nj:5 * nj])
        st_rows = np.ascontiguousarray(rstate[b, :, :len(final_state)])
        sig = rsigma[b, :max(keep, 1)]
        info["sigma_min"] = float(np.nanmin(sig)) if np.isfinite(sig).any() else float("nan")
    else:
        series = {"x": light[:, b, 0:m].copy(), "tau": light[:, b, m:m + nj].copy()}
        terms, st_rows = {}, np.zeros((n, len(final_state)))
        info["record"] = "metrics"
    series["x_des"], series["e"] = ref[:, 0:m].copy(), np.zeros((n, m))
    law.state = final_state.copy()  # where the readable loop leaves the law
    info = {**info, "engine": "arm", "arm_engine": "compiled",
            "regularised_steps": int(reg[b, 0])}
    return assemble_result(name=mb.name, controller=law.name, dt=dt, t=t, series=series,
                           terms=terms, state=st_rows, state_labels=law.state_labels,
                           status=st, message=message, events=log, kept=keep, info=info)
