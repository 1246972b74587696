"""The tool point's Jacobian and its time derivative on a chain's own dofs, for the compiled
engine: ``mj_jac`` and ``mj_jacDot``'s arithmetic, column by column.

``mj_jac`` and ``mj_jacDot`` fill a 3 x nv matrix: in a batch of B arms in one model that is
O(B) work per member and O(B^2) per step, most of it clearing columns of the other members.
These kernels compute only the member's n columns, each exactly as MuJoCo does (hinge and slide
dofs, the only ones a ``Chain`` has; every one of them on the tool body's ancestor chain).
They are inlined into the engine's loop (a call with array arguments costs reference counts):

    offset = point - subtree_com[root]
    J[:, i]  = cdof_lin[i] + cdof_rot[i] x offset                                (mj_jac)
    Jd[:, i] = cdof_dot_lin[i] + cdof_dot_rot[i] x offset + cdof_rot[i] x pvel   (mj_jacDot)

and an axis code 3, 4, 5 is a row of the rotational Jacobian, cdof_rot[i] (its rate
cdof_dot_rot[i]), as ``mj_jac``'s and ``mj_jacDot``'s ``jacr`` (a pose task's last rows); a
code 6, 7 is that Jacobian's row along the world vector ``turn[code - 6]`` (a pointed axis's
rows T J_r, ``turn`` = T, ``pointing_frame_into``).

with pvel = cvel_lin[body] - offset x cvel_rot[body], the point's linear velocity
(``mju_transformSpatial``). tests/test_arm_engine.py holds them equal to MuJoCo's, bit for bit.
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["orientation_error_into", "point_jacobian", "point_jacobian_dot",
           "pointing_error_into", "pointing_frame_into", "tool_coordinates_into"]


@nb.njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2, r):
    """``mju_cross``'s component r of a x b."""
    if r == 0:
        return a1 * b2 - a2 * b1
    if r == 1:
        return a2 * b0 - a0 * b2
    return a0 * b1 - a1 * b0


@nb.njit(cache=True, inline="always")
def point_jacobian(cdof, subtree_com, root, point, dofs, axes, J, turn):
    """J (m, n) = rows ``axes`` of the point's Jacobian on ``dofs`` (n,): 0-2 the point's
    linear velocity, 3-5 the body's angular velocity, 6-7 its components along ``turn``
    (2, 3)."""
    o0 = point[0] - subtree_com[root, 0]
    o1 = point[1] - subtree_com[root, 1]
    o2 = point[2] - subtree_com[root, 2]
    for j in range(dofs.shape[0]):
        i = dofs[j]  # (scalar reads: an array view per dof costs more than the arithmetic)
        for a in range(axes.shape[0]):
            r = axes[a]
            if r >= 6:
                c = r - 6
                J[a, j] = (turn[c, 0] * cdof[i, 0] + turn[c, 1] * cdof[i, 1]
                           + turn[c, 2] * cdof[i, 2])
            elif r >= 3:
                J[a, j] = cdof[i, r - 3]
            else:
                J[a, j] = cdof[i, 3 + r] + _cross(cdof[i, 0], cdof[i, 1], cdof[i, 2], o0, o1,
                                                  o2, r)


@nb.njit(cache=True, inline="always")
def point_jacobian_dot(cdof, cdof_dot, cvel, subtree_com, root, body, point, dofs, axes, Jd,
                       turn):
    """Jd (m, n) = rows ``axes`` of the time derivative of the point's Jacobian on ``dofs``
    (codes 6-7: ``turn`` times the rotational rows' rate: their product with qd is the
    rows' own rate times qd, as the turn of ``turn`` drops out, ``afsmc.arm.task_model``)."""
    o0 = point[0] - subtree_com[root, 0]
    o1 = point[1] - subtree_com[root, 1]
    o2 = point[2] - subtree_com[root, 2]
    w0, w1, w2 = cvel[body, 0], cvel[body, 1], cvel[body, 2]
    p0 = cvel[body, 3] - _cross(o0, o1, o2, w0, w1, w2, 0)
    p1 = cvel[body, 4] - _cross(o0, o1, o2, w0, w1, w2, 1)
    p2 = cvel[body, 5] - _cross(o0, o1, o2, w0, w1, w2, 2)
    for j in range(dofs.shape[0]):
        i = dofs[j]
        for a in range(axes.shape[0]):
            r = axes[a]
            if r >= 6:
                c = r - 6
                Jd[a, j] = (turn[c, 0] * cdof_dot[i, 0] + turn[c, 1] * cdof_dot[i, 1]
                            + turn[c, 2] * cdof_dot[i, 2])
                continue
            if r >= 3:
                Jd[a, j] = cdof_dot[i, r - 3]
                continue
            Jd[a, j] = (cdof_dot[i, 3 + r] + _cross(cdof_dot[i, 0], cdof_dot[i, 1],
                                                    cdof_dot[i, 2], o0, o1, o2, r)) + \
                _cross(cdof[i, 0], cdof[i, 1], cdof[i, 2], p0, p1, p2, r)


@nb.njit(cache=True, inline="always")
def _e(xmat, frames, row, i, j):
    """(R R_d^T)[i, j] for R = xmat[tool] and R_d = frames[row], both (9,) row-major; ``xmat``
    is given as (xmats, tool) (an index, not a view: a view costs a reference count)."""
    xm, tool = xmat
    return (xm[tool, 3 * i] * frames[row, 3 * j] + xm[tool, 3 * i + 1] * frames[row, 3 * j + 1]
            + xm[tool, 3 * i + 2] * frames[row, 3 * j + 2])


@nb.njit(cache=True, inline="always")
def orientation_error_into(xmat, frames, row, into, at):
    """out[at:at + 3] = log(R R_d^T) (rad, world), ``afsmc.arm.orientation.orientation_error``
    in scalars: R = xmats[tool] of ``xmat`` = (xmats (k, 9), tool), R_d = frames[row] (9,);
    ``into`` = (out (B, m), b): written in out[b, at:at + 3]."""
    out, ob = into
    e00, e11, e22 = _e(xmat, frames, row, 0, 0), _e(xmat, frames, row, 1, 1), \
        _e(xmat, frames, row, 2, 2)
    cos = min(1.0, max(-1.0, 0.5 * (e00 + e11 + e22 - 1.0)))
    theta = math.acos(cos)
    v0 = 0.5 * (_e(xmat, frames, row, 2, 1) - _e(xmat, frames, row, 1, 2))
    v1 = 0.5 * (_e(xmat, frames, row, 0, 2) - _e(xmat, frames, row, 2, 0))
    v2 = 0.5 * (_e(xmat, frames, row, 1, 0) - _e(xmat, frames, row, 0, 1))
    if theta < 1e-8:
        out[ob, at], out[ob, at + 1], out[ob, at + 2] = v0, v1, v2
        return
    if math.pi - theta > 1e-6:
        f = theta / math.sin(theta)
        out[ob, at], out[ob, at + 1], out[ob, at + 2] = f * v0, f * v1, f * v2
        return
    # near pi: the axis from the symmetric part B = (E + E^T) / 2 - cos I, its sign from v
    k = 0 if e00 >= e11 and e00 >= e22 else (1 if e11 >= e22 else 2)
    bkk = max(_e(xmat, frames, row, k, k) - cos, 1e-300)
    a0 = (0.5 * (_e(xmat, frames, row, 0, k) + _e(xmat, frames, row, k, 0))
          - (cos if k == 0 else 0.0)) / math.sqrt(bkk)
    a1 = (0.5 * (_e(xmat, frames, row, 1, k) + _e(xmat, frames, row, k, 1))
          - (cos if k == 1 else 0.0)) / math.sqrt(bkk)
    a2 = (0.5 * (_e(xmat, frames, row, 2, k) + _e(xmat, frames, row, k, 2))
          - (cos if k == 2 else 0.0)) / math.sqrt(bkk)
    sgn = -1.0 if a0 * v0 + a1 * v1 + a2 * v2 < 0.0 else 1.0
    f = sgn * theta / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    out[ob, at], out[ob, at + 1], out[ob, at + 2] = f * a0, f * a1, f * a2


@nb.njit(cache=True, inline="always")
def _aq(xmat, axis, r, c):
    """A[r, c] of a pointing frame A = R Q: R = xmats[row] of ``xmat`` = (xmats, row), Q =
    qs[qb] of ``axis`` = (qs (B, 9), qb), both row-major (9,)."""
    xm, row = xmat
    qs, qb = axis
    return (xm[row, 3 * r] * qs[qb, c] + xm[row, 3 * r + 1] * qs[qb, 3 + c]
            + xm[row, 3 * r + 2] * qs[qb, 6 + c])


@nb.njit(cache=True, inline="always")
def pointing_frame_into(xmat, target, axis, turn):
    """turn (2, 3) = T = (A_d^T (I - u u^T))[:2], ``afsmc.arm.orientation.pointing_rows``:
    the tool's u = R Q e_z (R of ``xmat`` = (xmats, tool)), the target's A_d = R_d Q (R_d of
    ``target`` = (frames, row))."""
    u0, u1, u2 = _aq(xmat, axis, 0, 2), _aq(xmat, axis, 1, 2), _aq(xmat, axis, 2, 2)
    for c in range(2):
        a0, a1, a2 = _aq(target, axis, 0, c), _aq(target, axis, 1, c), _aq(target, axis, 2, c)
        au = a0 * u0 + a1 * u1 + a2 * u2
        turn[c, 0], turn[c, 1], turn[c, 2] = a0 - au * u0, a1 - au * u1, a2 - au * u2


@nb.njit(cache=True, inline="always")
def pointing_error_into(xmat, target, axis, into, at):
    """out[at:at + 2] = e_p (rad), ``afsmc.arm.orientation.pointing_error`` in scalars: the
    tool's R of ``xmat`` = (xmats, tool), R_d of ``target`` = (frames, row), the axis frame
    of ``axis`` = (qs (B, 9), qb); ``into`` = (out (B, m), b)."""
    out, ob = into
    u0, u1, u2 = _aq(xmat, axis, 0, 2), _aq(xmat, axis, 1, 2), _aq(xmat, axis, 2, 2)
    w0 = _aq(target, axis, 0, 0) * u0 + _aq(target, axis, 1, 0) * u1 + \
        _aq(target, axis, 2, 0) * u2
    w1 = _aq(target, axis, 0, 1) * u0 + _aq(target, axis, 1, 1) * u1 + \
        _aq(target, axis, 2, 1) * u2
    w2 = _aq(target, axis, 0, 2) * u0 + _aq(target, axis, 1, 2) * u1 + \
        _aq(target, axis, 2, 2) * u2
    s = math.hypot(w0, w1)
    if s < 1e-8:
        if w2 < 0.0:
            out[ob, at], out[ob, at + 1] = math.pi, 0.0
        else:
            out[ob, at], out[ob, at + 1] = -w1, w0
        return
    f = math.atan2(s, w2) / s
    out[ob, at], out[ob, at + 1] = -f * w1, f * w0


@nb.njit(cache=True, inline="always")
def tool_coordinates_into(point, axes, xmat, target, axis, into, turns):
    """out[b] = a tool's task coordinates: ``point``'s on the axes below 3, then its turn's
    (``turns`` 1: a pose's log(R R_d^T); 2: a pointed axis's e_p; 0: none); ``xmat`` =
    (xmats, tool), ``target`` = (frames, row) (R_d), ``axis`` = (qs, qb), ``into`` = (out, b)."""
    out, ob = into
    for a in range(axes.shape[0]):
        if axes[a] < 3:
            out[ob, a] = point[axes[a]]
    if turns == 1:
        orientation_error_into(xmat, target[0], target[1], into, 3)
    elif turns == 2:
        pointing_error_into(xmat, target, axis, into, 3)
