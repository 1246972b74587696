"""The compiled closed loop of every arm: B members stepped together in one numba function.

``step_members`` runs the loop of ``afsmc.sim.loop.python_loop`` (read its docstring for the
order of a step) for B members: the true arms are B copies in one MuJoCo model (B = 1: the
plant's own model, ``afsmc.sim.members``). The law's task-space model comes from one of two
sources, as the readable law's ``nominal`` does: MuJoCo on B copies of the nominal MJCF in
another model (each member its own mis-estimation), or the paper arm's closed forms (11)-(12)
(``afsmc.arm.two_link_kernels``). Per control step k:

1. ``mj_step1`` on the true model: positions, velocities, the tool point, its sensors; per
   member J_true (``chain_jacobian``: ``mj_jac``'s numbers on the member's own dofs) and the
   measurement (tool sensors where the arm has them, else the tool point and J_true qd; plus
   the seeded noise, then the quantization);
2. for a MuJoCo nominal model, of ``mj_fwdPosition`` and ``mj_fwdVelocity`` only the stages
   that form M, its factor, the Jacobians and the bias (``mj_kinematics``, ``mj_comPos``,
   ``mj_makeM``, ``mj_factorM``, ``mj_comVel``, ``mj_rne``: the same numbers, bit for bit, at
   two thirds of the cost), then per member J_hat, dJ_hat/dt (``chain_jacobian``); one
   ``mj_solveM`` gives M^-1 J^T and M^-1 h of every member at once (M is block diagonal over
   the members), one ``mj_mulM`` the posture term's M v;
3. per member: the task-space model (``task_kernels.task_space``, or the closed forms with
   their singularity check), the law's kernel (``afsmc.control.kernels``), the torque limits
   and the control delay, tau_ext = J_true^T F_ext, the checks, ctrl and qfrc_applied;
4. ``mj_forwardSkip(VEL)`` + ``mj_checkAcc`` + the model's integrator on the true model: the
   rest of ``mj_step``, so one forward pass of the plant per step, as the readable loop has.

On the paper's arm q, qd, tau equal the readable loop's bit for bit (tests/
test_engine_kernels.py); on a MuJoCo nominal model to rounding of the controller's arithmetic
(``kernels`` says why). A member that fails stops alone: its ctrl, qfrc_applied and qvel are
set to 0 and nothing it computed reaches MuJoCo. Between chunks of steps Python applies the
payload events, reports progress and sees Ctrl-C (``afsmc.sim.engine.run_members``).
"""

from __future__ import annotations

import math

import mujoco
import numba as nb
import numpy as np

from afsmc.arm import task_kernels as TK
from afsmc.arm import two_link_kernels as TL
from afsmc.arm.numpy_math import tmv
from afsmc.control import kernels as LK
from afsmc.sim import mujoco_c as mjc
from afsmc.sim.chain_jacobian import (
    point_jacobian,
    point_jacobian_dot,
    pointing_frame_into,
    tool_coordinates_into,
)

__all__ = ["FAILURES", "INTEGRATORS", "OK", "RUNNING", "step_members"]

RUNNING, OK = -1, 0
FAILURES = ("", "non-finite state", "singular", "non-finite torque", "unbounded torque",
            "tracking error")
_I = mujoco.mjtIntegrator
#: integrator -> how step 4 integrates (the branch of mj_step for it)
INTEGRATORS = {int(_I.mjINT_EULER): 0, int(_I.mjINT_RK4): 1, int(_I.mjINT_IMPLICIT): 2,
               int(_I.mjINT_IMPLICITFAST): 2}
# layout columns per member (B, 5, n): qpos, dof, actuator of the true model; qpos, dof of the
# nominal model. tools (B, 4): true tool id, its body, nominal tool id, its body
QP, DV, AC, NQ, NV = range(5)


@nb.njit(cache=True, nogil=True)  # threads step their own blocks side by side
def step_members(ma, da, mn, dn, k0, k1, n_steps, integ, substeps, site_kind, closed, axes,
                 lay, tools, roots, sensors, gear, qpos, qvel, ctrl, qfrc, sens, site_xpos,
                 xpos, cdof, subtree_com, nqpos, nqvel, nbias, nsite_xpos, nxpos, ncdof,
                 ncdof_dot, ncvel, nsubtree_com, npar, code, par, state, ref, fext, noise,
                 arr_i, quant, fk, delay, in_flight, lim, max_error, max_torque, status, kept,
                 value, full, rec_j, rec_t, rec_terms, rstate, rsigma, reg, light, xmat, nxmat,
                 frames, axq, rec_R):
    """Steps k0 .. k1-1 of every running member; returns the first step not run."""
    B, _, n = lay.shape
    m = axes.shape[0]
    pose = m == 6  # a pose task: rows 3-5 the orientation error log(R R_d^T) and omega
    pointing = m == 5  # a pointed axis: rows 3-4 its error e_p and T omega
    turns = 1 if pose else (2 if pointing else 0)  # the tool's turn in its coordinates
    turn = np.zeros((2, 3))  # the pointing frame's first two axes (world)
    nv_n = nqvel.shape[0]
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
    # member b's measurement and reference, copied for the law (no array views in the loop)
    qb, qdb, xb, xdb, rb = np.zeros(n), np.zeros(n), np.zeros(m), np.zeros(m), np.zeros(3 * m)
    dofs, Jb, fb = np.zeros(n, dtype=np.int64), np.zeros((m, n)), np.zeros(m)
    terms, te = np.zeros((3, m)), np.zeros(n)
    ws, lv = np.zeros((7, m, m)), np.zeros((6, m))  # the kernels' scratch
    psi = np.zeros((m, max(1, int(par[:, 6].max()))))
    rate = np.zeros(max(LK.MAX_RULES, state.shape[1]))
    for k in range(k0, k1):
        mjc.mj_step1(ma, da)
        for b in range(B):  # 1. the measurement
            if status[b] != RUNNING:
                continue
            finite = True
            for j in range(n):
                qm[b, j], qdm[b, j] = qpos[lay[b, QP, j]], qvel[lay[b, DV, j]]
                finite = finite and math.isfinite(qm[b, j]) and math.isfinite(qdm[b, j])
            if not finite:
                status[b], kept[b] = 1, k
                continue
            for i in range(3):
                pt[i] = site_xpos[tools[b, 0], i] if site_kind else xpos[tools[b, 0], i]
            for j in range(n):
                dofs[j] = lay[b, DV, j]
            if pointing:
                pointing_frame_into((xmat, tools[b, 0]), (frames, arr_i[b, 3] * n_steps + k),
                                    (axq, b), turn)
            point_jacobian(cdof, subtree_com, roots[b, 0], pt, dofs, axes, Jb, turn)
            for a in range(m):
                for j in range(n):
                    Jt[b, a, j] = Jb[a, j]
            if sensors[b, 0] >= 0:  # the arm's tool sensors
                for a in range(m):
                    xm[b, a] = sens[sensors[b, 0] + axes[a]]
                    xdm[b, a] = sens[sensors[b, 1] + axes[a]]
            else:
                tool_coordinates_into(pt, axes, (xmat, tools[b, 0]),
                                      (frames, arr_i[b, 3] * n_steps + k), (axq, b), (xm, b),
                                      turns)
                for a in range(m):
                    v = 0.0
                    for j in range(n):
                        v += Jb[a, j] * qdm[b, j]
                    xdm[b, a] = v
            ri = arr_i[b, 0]
            if full:
                for j in range(n):
                    rec_j[b, k, j], rec_j[b, k, n + j] = qm[b, j], qdm[b, j]
                for a in range(m):
                    rec_t[b, k, a], rec_t[b, k, m + a] = xm[b, a], xdm[b, a]
                for i in range(state.shape[1]):
                    rstate[b, k, i] = state[b, i]
                if rec_R.shape[1] > 0:  # a pose's or pointing task's true tool orientation
                    for i in range(9):
                        rec_R[b, k, i] = xmat[tools[b, 0], i]
            else:
                for a in range(m):
                    light[k - k0, b, a] = xm[b, a]
            if m == 2:
                err[b] = math.hypot(xm[b, 0] - ref[ri, k, 0], xm[b, 1] - ref[ri, k, 1])
            else:
                e2 = 0.0
                for a in range(min(m, 3)):  # the tool point's (a pose's orientation apart)
                    e2 += (xm[b, a] - ref[ri, k, a]) ** 2
                err[b] = math.sqrt(e2)
            wi = arr_i[b, 2]
            if wi >= 0:
                for a in range(m):
                    xm[b, a] += noise[wi, k, a]
                    xdm[b, a] += noise[wi, k, m + a]
                for j in range(n):
                    qm[b, j] += noise[wi, k, 2 * m + j]
                    qdm[b, j] += noise[wi, k, 2 * m + n + j]
            if quant[b, 0] > 0.0:  # encoder steps, after the noise
                for j in range(n):
                    qm[b, j] = np.rint(qm[b, j] / quant[b, 0]) * quant[b, 0]
            if quant[b, 1] > 0.0:
                for a in range(m):
                    xm[b, a] = np.rint(xm[b, a] / quant[b, 1]) * quant[b, 1]
            if not closed:
                for j in range(n):
                    nqpos[lay[b, NQ, j]], nqvel[lay[b, NV, j]] = qm[b, j], qdm[b, j]
        if not closed:  # 2. the nominal model at the measured states
            mjc.mj_kinematics(mn, dn)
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
                row = arr_i[b, 3] * n_steps + k
                tool_coordinates_into(pt, axes, (nxmat, tools[b, 2]), (frames, row), (axq, b),
                                      (xn, b), turns)
                if pointing:
                    pointing_frame_into((nxmat, tools[b, 2]), (frames, row), (axq, b), turn)
                point_jacobian(ncdof, nsubtree_com, roots[b, 1], pt, lay[b, NV], axes, Jn[b],
                               turn)
                point_jacobian_dot(ncdof, ncdof_dot, ncvel, nsubtree_com, roots[b, 1],
                                   tools[b, 3], pt, lay[b, NV], axes, Jd[b], turn)
                LK.posture_vector(par[b], qm[b], qdm[b], Mv)
                for j in range(n):
                    dj = lay[b, NV, j]
                    for a in range(m):
                        Y[a, dj] = Jn[b, a, j]
                    Y[m, dj] = nbias[dj]
                    V[dj] = Mv[j]
            mjc.mj_solveM(mn, dn, X.ctypes.data, Y.ctypes.data, m + 1)
            mjc.mj_mulM(mn, dn, MV.ctypes.data, V.ctypes.data)
        running = False
        for b in range(B):  # 3. the task-space model, the law, the checks
            if status[b] != RUNNING:
                continue
            for j in range(n):
                qb[j], qdb[j] = qm[b, j], qdm[b, j]
            for a in range(m):
                xb[a], xdb[a] = xm[b, a], xdm[b, a]
            for i in range(3 * m):
                rb[i] = ref[arr_i[b, 0], k, i]
            if closed:
                det = TL.task_space_into(npar[b], qb, qdb, fk[b], xb, xdb, J, Mx, Hx)
                if det == det:
                    status[b], kept[b], value[b] = 2, k, det
                    continue
            else:
                for j in range(n):
                    dj = lay[b, NV, j]
                    Minv_h[j], h[j], Mv[j] = X[m, dj], nbias[dj], MV[dj]
                    for a in range(m):
                        MinvJT[j, a] = X[a, dj]
                J[:, :] = Jn[b]
                regularised, sigma = TK.task_space(J, Jd[b], MinvJT, Minv_h, qdm[b],
                                                   par[b, 5], Mx, Hx, Jbar, NT, ws, m > 3)
                if full:
                    rsigma[b, k] = sigma
                if regularised:
                    if reg[b, 0] == 0:
                        reg[b, 1] = k
                    reg[b, 0] += 1
                if fk[b]:  # feedback nominal_fk: the law's own kinematics, never the truth
                    for a in range(m):
                        xb[a] = xn[b, a]
                    TK.mv(J, qdb, xdb)
            LK.law_step(code[b], par[b], state[b], qb, qdb, xb, xdb, rb, J, Mx, Hx, NT, Mv, h,
                        F, tau, s, terms, null, lv, psi, rate)
            raw_max, finite = 0.0, True
            for a in range(m):
                finite = finite and math.isfinite(F[a])
            for j in range(n):
                raw_max = max(raw_max, abs(tau[j]))
                finite = finite and math.isfinite(tau[j])
                tau[j] = min(max(tau[j], -lim[b, j]), lim[b, j]) if tau[j] == tau[j] else tau[j]
            if delay[b] > 0:  # apply the command of step k - d, keep this one for k + d
                slot = k % delay[b]
                for j in range(n):
                    tau[j], in_flight[b, slot, j] = in_flight[b, slot, j], tau[j]
            for a in range(m):
                fb[a] = fext[arr_i[b, 1], k, a]
                for j in range(n):
                    Jb[a, j] = Jt[b, a, j]
            tmv(Jb, fb, te)
            if full:
                for a in range(m):
                    rec_t[b, k, 2 * m + a], rec_t[b, k, 3 * m + a] = s[a], F[a]
                    for i in range(3):
                        rec_terms[b, k, i, a] = terms[i, a]
                for j in range(n):
                    rec_j[b, k, 2 * n + j], rec_j[b, k, 3 * n + j] = tau[j], te[j]
                    rec_j[b, k, 4 * n + j] = null[j]
            else:
                for j in range(n):
                    light[k - k0, b, m + j] = tau[j]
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
