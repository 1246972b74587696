"""Runs of any arm on the compiled engine: one run (``simulate_arm_compiled``, the arguments
of ``afsmc.sim.loop.python_loop``) or a batch of runs of one arm (``simulate_arm_batch``).

``arm_engine_support`` says why a run needs the readable loop (None: it does not): a law
without a kernel (a user's own, or a built-in one with a method replaced) or an integrator
the engine does not step. The choice is recorded in ``result.info["engine"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm.chain import Chain
from afsmc.arm.task_model import NominalArm
from afsmc.control.base import TaskSpaceController
from afsmc.control.kernels import supports
from afsmc.sim.arm_engine import INTEGRATORS, ArmMember, run_arm_members
from afsmc.sim.arm_members import MemberModels, batchable
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.plant import MjcfPlant
from afsmc.sim.result import RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = ["ArmRun", "arm_batch_key", "arm_engine_support", "simulate_arm_batch",
           "simulate_arm_compiled"]


def arm_engine_support(*, law: TaskSpaceController, model: mujoco.MjModel) -> str | None:
    """Why the compiled engine cannot run this law on this model (None: it can)."""
    from afsmc.arm.task_model import NominalArm

    if not supports(law):
        return f"controller {law.name}: no compiled kernel (a law of one's own)"
    if not isinstance(law.nominal, NominalArm):
        return "the law's nominal model is not MuJoCo's model of an arm"
    if int(model.opt.integrator) not in INTEGRATORS:
        return f"integrator {mujoco.mjtIntegrator(model.opt.integrator).name}: not compiled"
    return None


def _limit(plant_limit: np.ndarray, torque_limit: np.ndarray | None) -> np.ndarray | None:
    lim = plant_limit if torque_limit is None else np.minimum(
        np.asarray(torque_limit, dtype=float), plant_limit)
    return None if np.all(np.isinf(lim)) else lim


def _member(*, law: TaskSpaceController, trajectory: Trajectory, t: np.ndarray, q0, qd0,
            F_ext, events, limit, max_error, max_torque, name, sensor_noise, m: int,
            substeps: int = 1, control_delay: int = 0,
            quantization: tuple[float, float] = (0.0, 0.0),
            feedback: str = "sensor") -> ArmMember:
    n = len(t)
    return ArmMember(
        law=law, x_ref=np.concatenate(trajectory.sample(t), axis=1),
        F_ext=np.zeros((n, m)) if F_ext is None else np.asarray(F_ext, dtype=float),
        noise=None if sensor_noise is None else np.concatenate(sensor_noise, axis=1),
        q0=np.asarray(q0, dtype=float), qd0=np.asarray(qd0, dtype=float), torque_limit=limit,
        events=tuple(events), max_error=max_error, max_torque=max_torque, name=name,
        substeps=int(substeps), control_delay=int(control_delay),
        quantization=(float(quantization[0]), float(quantization[1])),
        nominal_fk=feedback == "nominal_fk")


def simulate_arm_compiled(*, plant: MjcfPlant, law: TaskSpaceController, nominal: NominalArm,
                          trajectory: Trajectory, duration: float, dt: float, q0: np.ndarray,
                          qd0: np.ndarray, F_ext: np.ndarray | None = None,
                          events: tuple[PayloadEvent, ...] = (),
                          torque_limit: np.ndarray | None = None, max_error: float = 0.5,
                          max_torque: float = 1e5, name: str = "run",
                          sensor_noise: tuple[np.ndarray, ...] | None = None,
                          substeps: int = 1, control_delay: int = 0,
                          quantization: tuple[float, float] = (0.0, 0.0),
                          feedback: str = "sensor", progress=None) -> RunResult:
    """The readable loop's run on the compiled engine (same arguments, same result)."""
    if abs(plant.timestep * substeps - dt) > 1e-15:
        raise ValueError(f"dt {dt:g} s: the arm's model steps {plant.timestep:g} s "
                         f"({substeps} substeps)")
    reason = arm_engine_support(law=law, model=plant.model)
    if reason is not None:
        raise ValueError(f"engine compiled: {reason}")
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    member = _member(law=law, trajectory=trajectory, t=t, q0=q0, qd0=qd0, F_ext=F_ext,
                     events=events, limit=_limit(plant.ctrl_limit, torque_limit),
                     max_error=max_error, max_torque=max_torque, name=name,
                     sensor_noise=sensor_noise, m=plant.chain.m, substeps=substeps,
                     control_delay=control_delay, quantization=quantization,
                     feedback=feedback)
    models = MemberModels.single(name=plant.source.name, chain=plant.chain,
                                 true_model=plant.model, true_data=plant.data, nominal=nominal)
    (result,) = run_arm_members(models, [member], dt=dt, n=n, progress=progress)
    return result


@dataclass
class ArmRun:
    """One run of a batch: ``plant`` and ``nominal`` as for the readable loop (each run its
    own), their specs (``true_spec``: the arm with the run's payload; ``nominal_spec``: its
    controller's model), and the rest of the readable loop's arguments."""

    plant: MjcfPlant
    nominal: NominalArm
    true_spec: mujoco.MjSpec
    nominal_spec: mujoco.MjSpec
    law: TaskSpaceController
    trajectory: Trajectory
    duration: float
    dt: float
    q0: np.ndarray
    qd0: np.ndarray
    F_ext: np.ndarray | None = None
    events: tuple[PayloadEvent, ...] = ()
    torque_limit: np.ndarray | None = None
    max_error: float = 0.5
    max_torque: float = 1e5
    name: str = "run"
    sensor_noise: tuple[np.ndarray, ...] | None = None
    substeps: int = 1
    control_delay: int = 0
    quantization: tuple[float, float] = (0.0, 0.0)
    feedback: str = "sensor"


def arm_batch_key(run: ArmRun) -> tuple | None:
    """Runs with the same key can share a batch; None: this run goes alone."""
    model = run.plant.model
    if arm_engine_support(law=run.law, model=model) or batchable(model):
        return None
    ch = run.plant.chain
    return (str(run.plant.source.mjcf), ch.tool, ch.joints, round(run.duration / run.dt) + 1,
            float(run.dt), run.substeps, tuple(model.opt.gravity), int(model.opt.integrator),
            int(model.nbody), int(run.nominal.model.nbody))


def simulate_arm_batch(runs: Sequence[ArmRun], *, full: bool = True,
                       progress=None) -> list[RunResult]:
    """Run B runs of one arm together (one ``arm_batch_key``); results in order, each as
    the readable loop gives it (``full=False``: only x, x_des, e and tau, for metrics)."""
    keys = {arm_batch_key(r) for r in runs}
    if None in keys or len(keys) != 1:
        raise ValueError("simulate_arm_batch: the runs need the compiled engine and one arm, "
                         "time step and length (see arm_batch_key)")
    r0 = runs[0]
    n = round(r0.duration / r0.dt) + 1
    t = np.arange(n) * r0.dt
    chain: Chain = r0.plant.chain
    models = MemberModels.batch(name=r0.plant.source.name, chain=chain,
                                true_specs=[r.true_spec for r in runs],
                                nominal_specs=[r.nominal_spec for r in runs])
    members = [_member(law=r.law, trajectory=r.trajectory, t=t, q0=r.q0, qd0=r.qd0,
                       F_ext=r.F_ext, events=r.events,
                       limit=_limit(r.plant.ctrl_limit, r.torque_limit), max_error=r.max_error,
                       max_torque=r.max_torque, name=r.name, sensor_noise=r.sensor_noise,
                       m=chain.m, substeps=r.substeps, control_delay=r.control_delay,
                       quantization=r.quantization, feedback=r.feedback) for r in runs]
    return run_arm_members(models, members, dt=r0.dt, n=n, full=full, progress=progress,
                           info={"batch_size": len(runs)})
