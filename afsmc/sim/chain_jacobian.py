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

with pvel = cvel_lin[body] - offset x cvel_rot[body], the point's linear velocity
(``mju_transformSpatial``). tests/test_arm_engine.py holds them equal to MuJoCo's, bit for bit.
"""

from __future__ import annotations

import numba as nb

__all__ = ["point_jacobian", "point_jacobian_dot"]


@nb.njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2, r):
    """``mju_cross``'s component r of a x b."""
    if r == 0:
        return a1 * b2 - a2 * b1
    if r == 1:
        return a2 * b0 - a0 * b2
    return a0 * b1 - a1 * b0


@nb.njit(cache=True, inline="always")
def point_jacobian(cdof, subtree_com, root, point, dofs, axes, J):
    """J (m, n) = rows ``axes`` of the point's Jacobian on ``dofs`` (n,)."""
    o0 = point[0] - subtree_com[root, 0]
    o1 = point[1] - subtree_com[root, 1]
    o2 = point[2] - subtree_com[root, 2]
    for j in range(dofs.shape[0]):
        i = dofs[j]  # (scalar reads: an array view per dof costs more than the arithmetic)
        for a in range(axes.shape[0]):
            r = axes[a]
            J[a, j] = cdof[i, 3 + r] + _cross(cdof[i, 0], cdof[i, 1], cdof[i, 2], o0, o1, o2, r)


@nb.njit(cache=True, inline="always")
def point_jacobian_dot(cdof, cdof_dot, cvel, subtree_com, root, body, point, dofs, axes, Jd):
    """Jd (m, n) = rows ``axes`` of the time derivative of the point's Jacobian on ``dofs``."""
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
            Jd[a, j] = (cdof_dot[i, 3 + r] + _cross(cdof_dot[i, 0], cdof_dot[i, 1],
                                                    cdof_dot[i, 2], o0, o1, o2, r)) + \
                _cross(cdof[i, 0], cdof[i, 1], cdof[i, 2], p0, p1, p2, r)
