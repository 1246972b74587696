"""MuJoCo's C API as external functions that numba-compiled loops call directly.

The compiled engine (``afsmc.sim.engine``) steps MuJoCo from inside one ``@numba.njit`` loop,
without a Python call per step. It calls the very library the ``mujoco`` Python bindings
loaded: ``dlopen`` of the same file returns the instance already mapped into the process, so
these functions are the bindings' own code, run on the bindings' own ``mjModel``/``mjData``.

Pointers (``mjModel*``, ``mjData*``) travel as unsigned 64-bit integers by value (the same ABI
as a pointer on the 64-bit platforms MuJoCo supports): ``MjModel._address`` and
``MjData._address`` give them.
"""

from __future__ import annotations

import glob
import os

import llvmlite.binding as llvm
import mujoco
from numba.core import types

__all__ = [
    "LIB_PATH",
    "MJSTAGE_VEL",
    "mj_Euler",
    "mj_RungeKutta",
    "mj_checkAcc",
    "mj_comPos",
    "mj_comVel",
    "mj_factorM",
    "mj_forwardSkip",
    "mj_fwdPosition",
    "mj_fwdVelocity",
    "mj_implicit",
    "mj_jac",
    "mj_jacDot",
    "mj_kinematics",
    "mj_makeM",
    "mj_mulM",
    "mj_rne",
    "mj_solveM",
    "mj_step",
    "mj_step1",
]


def _library_path() -> str:
    here = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(glob.glob(os.path.join(here, pattern)))
        if found:
            return found[0]
    raise ImportError(f"no MuJoCo shared library beside {mujoco.__file__}")


LIB_PATH = _library_path()
# the symbols resolve by name at link time (so numba can cache the compiled loop on disk)
llvm.load_library_permanently(LIB_PATH)

#: mjtStage: forward dynamics from the acceleration stage on (position and velocity are done)
MJSTAGE_VEL = int(mujoco.mjtStage.mjSTAGE_VEL)

_P = types.uint64  # a pointer, by value
#: mj_step(m, d): the full step (checks, forward, integration)
mj_step = types.ExternalFunction("mj_step", types.void(_P, _P))
#: mj_step1(m, d): checks, position and velocity stages and their sensors (the measurement)
mj_step1 = types.ExternalFunction("mj_step1", types.void(_P, _P))
#: mj_forwardSkip(m, d, skipstage, skipsensor): forward dynamics from ``skipstage`` on
mj_forwardSkip = types.ExternalFunction("mj_forwardSkip",
                                        types.void(_P, _P, types.intc, types.intc))
#: mj_checkAcc(m, d): the acceleration check that mj_step runs before integrating
mj_checkAcc = types.ExternalFunction("mj_checkAcc", types.void(_P, _P))
#: mj_RungeKutta(m, d, N): N-stage Runge-Kutta integration from the current forward pass
mj_RungeKutta = types.ExternalFunction("mj_RungeKutta", types.void(_P, _P, types.intc))
#: mj_Euler(m, d), mj_implicit(m, d): the other integrators of mj_step
mj_Euler = types.ExternalFunction("mj_Euler", types.void(_P, _P))
mj_implicit = types.ExternalFunction("mj_implicit", types.void(_P, _P))
#: mj_fwdPosition(m, d), mj_fwdVelocity(m, d): forward dynamics' position and velocity stages
mj_fwdPosition = types.ExternalFunction("mj_fwdPosition", types.void(_P, _P))
mj_fwdVelocity = types.ExternalFunction("mj_fwdVelocity", types.void(_P, _P))
#: mj_jac(m, d, jacp, jacr, point, body), mj_jacDot(...): a point's Jacobian (3 x nv) and its
#: time derivative; jacr may be 0 (NULL); arrays by their data pointers
mj_jac = types.ExternalFunction("mj_jac", types.void(_P, _P, _P, _P, _P, types.intc))
mj_jacDot = types.ExternalFunction("mj_jacDot", types.void(_P, _P, _P, _P, _P, types.intc))
#: mj_solveM(m, d, x, y, n): x = M^-1 y for n vectors (n x nv); mj_mulM(m, d, res, vec): M vec
mj_solveM = types.ExternalFunction("mj_solveM", types.void(_P, _P, _P, _P, types.intc))
mj_mulM = types.ExternalFunction("mj_mulM", types.void(_P, _P, _P, _P))
#: the stages a controller's model needs, one by one (what mj_fwdPosition and mj_fwdVelocity
#: compute of M, its factor, the Jacobians and the bias, without the rest): mj_kinematics,
#: mj_comPos, mj_makeM, mj_factorM, mj_comVel (m, d); mj_rne(m, d, flg_acc, result)
mj_kinematics = types.ExternalFunction("mj_kinematics", types.void(_P, _P))
mj_comPos = types.ExternalFunction("mj_comPos", types.void(_P, _P))
mj_makeM = types.ExternalFunction("mj_makeM", types.void(_P, _P))
mj_factorM = types.ExternalFunction("mj_factorM", types.void(_P, _P))
mj_comVel = types.ExternalFunction("mj_comVel", types.void(_P, _P))
mj_rne = types.ExternalFunction("mj_rne", types.void(_P, _P, types.intc, _P))
