"""Running an arm's closed loop: ``simulate`` picks the loop that runs it.

``simulate`` takes plain values (a plant, a controller, a trajectory, arrays), never a scenario:
the paper's two-link arm or any arm from an MJCF, each with its law's nominal model.
Two loops run one specification (``afsmc.sim.loop``'s docstring gives the order of a step).
``python_loop`` is the reference, readable beside the paper, and runs anything. The compiled
engine (``afsmc.sim.engine``) runs the same steps as numba code calling MuJoCo's C API, with
each built-in law as a kernel held equal to its readable class by tests; ``simulate`` takes it
whenever the run allows (``engine_support`` says why not otherwise) and records the choice in
``result.info["engine"]``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from afsmc.control.base import TaskSpaceController
from afsmc.sim.loop import FEEDBACK_MODES, python_loop
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.plant import MjcfPlant, MujocoPlant, Plant
from afsmc.sim.result import RunResult
from afsmc.sim.trajectories import Trajectory

if TYPE_CHECKING:
    from afsmc.sim.members import Member

__all__ = ["ENGINES", "FEEDBACK_MODES", "PayloadEvent", "engine_support", "member",
           "python_loop", "simulate", "torque_limit_of"]

ENGINES = ("auto", "compiled", "readable")
#: the readable loop's former name, still accepted
ENGINE_ALIASES = {"python": "readable"}


def engine_support(*, plant: Plant, controller: TaskSpaceController, substeps: int = 1,
                   trajectory: Any = None, **_ignored) -> str | None:
    """Why the compiled engine cannot run this (None: it can). Every argument of ``simulate``
    that the compiled loop does not implement must be refused here."""
    from afsmc.arm.task_model import NominalArm, TwoLinkNominal
    from afsmc.control import kernels
    from afsmc.sim.engine import INTEGRATORS

    if not isinstance(plant, MujocoPlant | MjcfPlant):
        return f"plant {type(plant).__name__}: the compiled engine steps MuJoCo only"
    if not kernels.supports(controller):
        return (f"law {type(controller).__module__}.{type(controller).__name__}: no compiled "
                "kernel (a law of one's own, or a built-in one with a method replaced)")
    nominal = controller.nominal
    if not (isinstance(nominal, NominalArm) or (isinstance(nominal, TwoLinkNominal)
            and plant.dims == (2, 2))):
        return ("the law's nominal model is neither MuJoCo's model of the arm nor the "
                "two-link arm's closed forms")
    if plant.integrator not in INTEGRATORS:
        return f"integrator {mujoco.mjtIntegrator(plant.integrator).name}: not compiled"
    if substeps < 1:
        return "substeps < 1"
    return None


def simulate(
    *,
    plant: Plant,
    controller: TaskSpaceController,
    trajectory: Trajectory,
    duration: float,
    dt: float,
    q0: np.ndarray,
    qd0: np.ndarray,
    T_dX: np.ndarray | None = None,
    sensor_noise: np.ndarray | None = None,
    substeps: int = 1,
    torque_limit: np.ndarray | None = None,
    feedback: str = "sensor",
    events: tuple[PayloadEvent, ...] = (),
    max_error: float = 0.5,
    max_torque: float = 1e5,
    control_delay: int = 0,
    quantization: tuple[float, float] = (0.0, 0.0),
    name: str = "run",
    progress: Callable[[int, int], None] | None = None,
    engine: str = "auto",
) -> RunResult:
    """Run the closed loop for ``duration`` s at control period ``dt`` s; returns a RunResult.

    n joints, m task axes (the paper's arm: 2 and 2). T_dX: task-space disturbance per control
    step (N), shape (N, m), N = round(duration/dt) + 1. sensor_noise: additive noise on
    (x, xd, q, qd) of the measurement, widths (m, m, n, n) (the paper arm's (N, 4, 2) array is
    the same four). torque_limit: (n,) N m, |tau_i| <= limit_i, with the motors' own limits.
    feedback: "sensor" (the tool sensor) or "nominal_fk" (X from the joint angles through the
    controller's nominal kinematics).
    control_delay: whole control periods between computing a torque and applying it (the
    recorded ``tau`` is the applied one). quantization: (joint_position rad, tip_position m)
    resolutions of the measurement, 0 = none.
    engine: "auto" (compiled when ``engine_support`` allows, else the readable loop),
    "compiled" (ValueError when it cannot) or "readable" (the reference loop; "python" is
    accepted for it). ``result.info["engine"]`` says which ran: "compiled" or "readable".
    """
    if feedback not in FEEDBACK_MODES:
        raise ValueError(f"feedback must be one of {FEEDBACK_MODES}")
    engine = ENGINE_ALIASES.get(engine, engine)
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}")
    args: dict[str, Any] = dict(
                plant=plant, controller=controller, trajectory=trajectory, duration=duration,
                dt=dt, q0=q0, qd0=qd0, T_dX=T_dX, sensor_noise=sensor_noise, substeps=substeps,
                torque_limit=torque_limit, feedback=feedback, events=events,
                max_error=max_error, max_torque=max_torque, control_delay=control_delay,
                quantization=quantization, name=name, progress=progress)
    reason = None if engine == "readable" else engine_support(**args)
    if engine == "compiled" and reason is not None:
        raise ValueError(f"engine compiled: {reason}")
    if engine == "readable" or reason is not None:
        result = python_loop(**{**args, "torque_limit": torque_limit_of(plant, torque_limit)})
        result.info["engine"] = "readable"
        result.info["engine_reason"] = reason or "asked for"
    else:
        result = _compiled(**args)
    chain = getattr(plant, "chain", None)
    if chain is not None and result.steps:  # an MJCF arm's joint limits that acted
        from afsmc.sim.joint_limits import limit_events

        acted, steps = limit_events(plant.model, chain.joints, result.t,  # type: ignore[attr-defined]
                                    result.q)
        if acted:
            result.events[:] = sorted([*result.events, *acted], key=lambda ev: ev.t)
            result.info["joint_limit_steps"] = steps
    run_info = getattr(plant, "run_info", None)  # what the plant says of itself, if anything
    if run_info is not None:
        result.info.update(run_info(result.info["engine"]))
    return result


def torque_limit_of(plant: Plant, torque_limit: np.ndarray | None) -> np.ndarray | None:
    """|tau| <= this (N m, (n,)): the run's limit and the motors' own (gear x ctrlrange, where
    the model limits ctrl); None where neither limits."""
    own = getattr(plant, "ctrl_limit", None)
    lim = own if torque_limit is None else (np.asarray(torque_limit, dtype=float) if own is None
                                            else np.minimum(torque_limit, own))
    return None if lim is None or np.all(np.isinf(lim)) else np.asarray(lim, dtype=float)


def member(*, controller: TaskSpaceController, trajectory: Trajectory, duration: float,
           dt: float, q0, qd0, T_dX=None, sensor_noise=None, substeps: int = 1,
           torque_limit=None, feedback: str = "sensor", events=(), max_error: float = 0.5,
           max_torque: float = 1e5, control_delay: int = 0,
           quantization: tuple[float, float] = (0.0, 0.0), name: str = "run", plant: Plant,
           **_ignored) -> Member:
    """``simulate``'s arguments as one member of the compiled engine."""
    from afsmc.sim.members import Member

    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    noise = None
    if sensor_noise is not None:  # (x, xd, q, qd) per step, side by side
        noise = np.concatenate([np.asarray(w, dtype=float) for w in (
            np.asarray(sensor_noise).transpose(1, 0, 2) if isinstance(sensor_noise, np.ndarray)
            else sensor_noise)], axis=1)
    return Member(
        law=controller, x_ref=np.concatenate(trajectory.sample(t), axis=1),
        F_ext=-(np.zeros((n, controller.m)) if T_dX is None else np.asarray(T_dX, dtype=float)),
        noise=noise, q0=np.asarray(q0, dtype=float), qd0=np.asarray(qd0, dtype=float),
        torque_limit=torque_limit_of(plant, torque_limit), events=tuple(events),
        max_error=max_error, max_torque=max_torque, name=name, substeps=int(substeps),
        control_delay=int(control_delay),
        quantization=(float(quantization[0]), float(quantization[1])),
        nominal_fk=feedback == "nominal_fk",
        frames=trajectory.frames(t).reshape(n, 9) if hasattr(trajectory, "frames") else None,
        axis_frame=getattr(trajectory, "axis_frame", None))


def _compiled(*, plant, controller, progress, **args) -> RunResult:
    """One run on the compiled engine: a batch of one member on the plant's own model."""
    from afsmc.sim.engine import run_members
    from afsmc.sim.members import MemberModels

    one = member(plant=plant, controller=controller, **args)
    n = round(args["duration"] / args["dt"]) + 1
    (result,) = run_members(MemberModels.single(plant, controller.nominal), [one],
                            dt=args["dt"], n=n, progress=progress)
    if progress is not None:
        progress(n, n)
    return result
