"""Running the paper arm's closed loop: ``simulate`` picks the loop that runs it.

``simulate`` takes plain values (a plant, a controller, a trajectory, arrays), never a scenario.
Two loops run one specification (``afsmc.sim.loop``'s docstring gives the order of a step).
``python_loop`` is the reference, readable beside the paper, and runs anything. The compiled
engine (``afsmc.sim.engine``) runs the same steps as numba code calling MuJoCo's C API, with
each built-in law as a kernel held equal to its readable class by tests; ``simulate`` takes it
whenever the run allows (``engine_support`` says why not otherwise) and records the choice in
``result.info["engine"]``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from afsmc.control.base import TaskSpaceController
from afsmc.sim.loop import FEEDBACK_MODES, python_loop
from afsmc.sim.outcome import PayloadEvent
from afsmc.sim.plant import MujocoPlant, Plant
from afsmc.sim.result import RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = ["ENGINES", "FEEDBACK_MODES", "PayloadEvent", "engine_support", "python_loop",
           "simulate"]

ENGINES = ("auto", "compiled", "readable")
#: the readable loop's former name, still accepted
ENGINE_ALIASES = {"python": "readable"}


def engine_support(*, plant: Plant, controller: TaskSpaceController, substeps: int = 1,
                   control_delay: int = 0, quantization: tuple[float, float] = (0.0, 0.0),
                   **_ignored) -> str | None:
    """Why the compiled engine cannot run this (None: it can). Every argument of ``simulate``
    that the compiled loop does not implement must be refused here."""
    from afsmc.control import kernels

    if not isinstance(plant, MujocoPlant):
        return f"plant {type(plant).__name__}: the compiled engine steps MuJoCo only"
    from afsmc.arm.task_model import TwoLinkNominal

    if not kernels.supports(controller):
        return f"law {type(controller).__module__}.{type(controller).__name__} has no kernel"
    if not isinstance(controller.nominal, TwoLinkNominal):
        return "the law's nominal model is not the two-link arm's closed forms"
    if substeps < 1:
        return "substeps < 1"
    if control_delay:
        return "plant.control_delay: the compiled engine applies each torque at once"
    if any(quantization):
        return "noise.quantization: the compiled engine does not quantize the measurement"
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

    T_dX: task-space disturbance per control step (N), shape (N, 2), N = round(duration/dt) + 1.
    sensor_noise: (N, 4, 2) additive noise on [x, xd, q, qd] of the measurement.
    torque_limit: (2,) N m, |tau_i| <= limit_i. feedback: "sensor" (tip sensor) or "nominal_fk"
    (X from the joint angles through the controller's nominal kinematics).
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
        result = python_loop(**args)
        result.info["engine"] = "readable"
        result.info["engine_reason"] = reason or "asked for"
        return result
    del args["control_delay"], args["quantization"]  # engine_support refused them unless 0
    return _compiled(**args)


def _compiled(*, plant, controller, trajectory, duration, dt, q0, qd0, T_dX, sensor_noise,
              substeps, torque_limit, feedback, events, max_error, max_torque, name,
              progress) -> RunResult:
    """One run on the compiled engine: a batch of one member on the plant's own model."""
    from afsmc.sim import engine

    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    member = engine.Member(
        controller=controller, x_ref=np.concatenate(trajectory.sample(t), axis=1),
        F_ext=-(np.zeros((n, 2)) if T_dX is None else np.asarray(T_dX, dtype=float)),
        noise=None if sensor_noise is None else np.asarray(sensor_noise).reshape(n, 8),
        q0=np.asarray(q0, dtype=float), qd0=np.asarray(qd0, dtype=float),
        torque_limit=None if torque_limit is None else np.asarray(torque_limit, dtype=float),
        feedback=feedback, events=tuple(events), max_error=max_error, max_torque=max_torque,
        name=name)
    m, ids = plant.model, plant.ids
    layout = np.array([[m.jnt_qposadr[m.joint("q1").id], m.jnt_dofadr[m.joint("q1").id],
                        ids.act_tau1, ids.tool_site, m.body_rootid[m.site_bodyid[ids.tool_site]],
                        ids.tip_pos_adr, ids.tip_vel_adr]])
    (result,) = engine.run_members(
        m, plant.data, layout, [member], dt=dt, n=n, substeps=substeps,
        set_payload=lambda _b, payload: plant.set_payload(payload), progress=progress,
        info={"substeps": substeps, "feedback": feedback})
    if progress is not None:
        progress(n, n)
    return result
