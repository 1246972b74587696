"""Many runs of one arm stepped together: B copies in one MjModel, one compiled loop.

Each member is its own copy of the arm (``plant.side_by_side``: its own true parameters and
payload), attached side by side in one model (``afsmc.sim.members``), so a member's numbers
are the numbers of the same arm alone (tests/test_engine_batch.py holds q, qd, tau equal to the
single run's, bit for bit). ``simulate_batch`` takes the arguments of ``simulate.simulate`` for
each member; the members share the arm, the time step, the number of steps, the substeps and
gravity (``batch_key`` says which runs can share a batch).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import mujoco

from afsmc.sim.result import RunResult
from afsmc.sim.simulate import engine_support, member

__all__ = ["BatchReset", "batch_key", "simulate_batch"]


def batch_key(run: Mapping[str, Any]) -> tuple | None:
    """Runs with the same key can share a batch; None: this run goes alone."""
    if engine_support(**run) is not None:
        return None
    plant, nominal = run["plant"], run["controller"].nominal
    if plant.batchable() is not None:
        return None
    has_nominal = hasattr(nominal, "model")
    if has_nominal and getattr(nominal, "spec", None) is None:
        return None  # a MuJoCo nominal model with no spec to copy
    return (plant.batch_signature(), round(run["duration"] / run["dt"]) + 1, float(run["dt"]),
            int(run.get("substeps", 1)), int(nominal.model.nbody) if has_nominal else 0)


def simulate_batch(runs: Sequence[Mapping[str, Any]], *, full: bool = True,
                   progress=None) -> list[RunResult]:
    """Run B simulate() argument sets together; results in order, each as ``simulate`` gives
    it (``full=False``: only x, x_des, e and tau are recorded, for metrics)."""
    from afsmc.sim.engine import run_members
    from afsmc.sim.members import MemberModels

    keys = {batch_key(r) for r in runs}
    if None in keys or len(keys) != 1:
        raise ValueError("simulate_batch: the runs need the compiled engine and one arm, "
                         "time step, length, substeps and gravity (see batch_key)")
    r0 = runs[0]
    n = round(r0["duration"] / r0["dt"]) + 1
    models = MemberModels.batch([r["plant"] for r in runs],
                                [r["controller"].nominal for r in runs])
    results = run_members(models, [member(**r) for r in runs], dt=r0["dt"], n=n, full=full,
                          progress=progress, info={"batch_size": len(runs)})
    if any(_bad_state_warnings(models.true_data)):  # counted since run_members' reset
        # MuJoCo reset the whole batch's state on one member's bad value: run each alone
        raise BatchReset("MuJoCo reset the batch (bad qpos/qvel/qacc)")
    for r, res in zip(runs, results, strict=True):
        res.info.update(r["plant"].run_info("compiled"))
    return results


class BatchReset(RuntimeError):
    """MuJoCo's own checks reset the batch's mjData: the members must be run alone."""


def _bad_state_warnings(d: mujoco.MjData) -> tuple[int, ...]:
    W = mujoco.mjtWarning
    return tuple(int(d.warning[w].number) for w in (W.mjWARN_BADQPOS, W.mjWARN_BADQVEL,
                                                    W.mjWARN_BADQACC))

