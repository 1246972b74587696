"""The simulation loop: the only place that loops. It records into preallocated arrays.

``simulate`` takes plain values (a plant, a controller, a trajectory, arrays), never a scenario.
At each control step k (t_k = k dt):
  1. apply the payload events due at t_k;
  2. observe the plant: joint state and tip sensor (plus seeded sensor noise, then the
     quantization of joint_position and tip_position to multiples of their resolution);
  3. the controller computes F_k and tau_k = J_hat^T F_k from the measurement and X_d(t_k);
  4. tau_k is clipped to the torque limits; with a ``control_delay`` of d periods the torque
     applied over [t_k, t_k+1] is the one computed at step k - d, and zero for k < d (no
     command has reached the actuators yet: they output nothing, as a driver does before its
     first command); tau_ext_k = J_true^T F_ext(t_k), F_ext = -T_dX;
  5. the plant advances ``substeps`` physics steps of dt / substeps with both held constant.
A non-finite value, a singular configuration, a commanded torque above ``max_torque`` (before
limits: a law that asks for it has lost the arm), or a tracking error beyond ``max_error``
ends the run with status "failed"; Ctrl-C ends it with status "interrupted". No exception
escapes from the plant or the controller: what was recorded is returned.

Two loops run this one specification. ``python_loop`` below is the reference, readable
beside the paper, and runs anything. The compiled engine (``afsmc.sim.engine``) runs the same
steps as numba code calling MuJoCo's C API, with each built-in law as a kernel held equal to
its readable class by tests; ``simulate`` takes it whenever the run allows (``engine_support``
says why not otherwise) and records the choice in ``result.info["engine"]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.control.base import TaskSpaceController
from afsmc.sim.outcome import PayloadEvent, assemble_result, due, event_record, failure_message
from afsmc.sim.plant import MujocoPlant, Plant
from afsmc.sim.result import SERIES, EventRecord, RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = ["ENGINES", "FEEDBACK_MODES", "PayloadEvent", "engine_support", "python_loop",
           "simulate"]

FEEDBACK_MODES = ("sensor", "nominal_fk")
ENGINES = ("auto", "compiled", "python")


def _finite(a: np.ndarray, b: np.ndarray) -> bool:
    """Every entry of two (2,) vectors is finite: their sum is not if one entry is not (and
    finite entries cannot overflow it: they are bounded far below 1e308 by max_torque)."""
    return math.isfinite(a[0] + a[1] + b[0] + b[1])


def engine_support(*, plant: Plant, controller: TaskSpaceController, substeps: int = 1,
                   control_delay: int = 0, quantization: tuple[float, float] = (0.0, 0.0),
                   **_ignored) -> str | None:
    """Why the compiled engine cannot run this (None: it can). Every argument of ``simulate``
    that the compiled loop does not implement must be refused here."""
    from afsmc.control import kernels

    if not isinstance(plant, MujocoPlant):
        return f"plant {type(plant).__name__}: the compiled engine steps MuJoCo only"
    if not kernels.supports(controller):
        return f"law {type(controller).__module__}.{type(controller).__name__} has no kernel"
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
    "compiled" (ValueError when it cannot) or "python" (the readable reference loop).
    """
    if feedback not in FEEDBACK_MODES:
        raise ValueError(f"feedback must be one of {FEEDBACK_MODES}")
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}")
    args: dict[str, Any] = dict(
                plant=plant, controller=controller, trajectory=trajectory, duration=duration,
                dt=dt, q0=q0, qd0=qd0, T_dX=T_dX, sensor_noise=sensor_noise, substeps=substeps,
                torque_limit=torque_limit, feedback=feedback, events=events,
                max_error=max_error, max_torque=max_torque, control_delay=control_delay,
                quantization=quantization, name=name, progress=progress)
    reason = None if engine == "python" else engine_support(**args)
    if engine == "compiled" and reason is not None:
        raise ValueError(f"engine compiled: {reason}")
    if engine == "python" or reason is not None:
        result = python_loop(**args)
        result.info["engine"] = "python"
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


def python_loop(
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
) -> RunResult:
    """The reference loop, one numpy law call and one plant call per step (see the module
    docstring); ``simulate``'s arguments."""
    if feedback not in FEEDBACK_MODES:
        raise ValueError(f"feedback must be one of {FEEDBACK_MODES}")
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    x_des, xd_des, xdd_des = trajectory.sample(t)
    T_dX = np.zeros((n, 2)) if T_dX is None else np.asarray(T_dX, dtype=float)
    F_ext = -T_dX
    rec = {key: np.zeros((n, 2)) for key in SERIES}
    rec["x_des"][:], rec["xd_des"][:], rec["F_ext"][:] = x_des, xd_des, F_ext
    terms = {key: np.zeros((n, 2)) for key in controller.term_names}
    state = np.zeros((n, controller.state.size))
    pending = sorted(events, key=lambda ev: ev.t)
    log: list[EventRecord] = []
    status, message = "ok", ""
    lim = None if torque_limit is None else np.asarray(torque_limit, dtype=float)
    every = max(1, n // 100)

    controller.reset()
    plant.reset(np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float))
    # the loop body writes rows of preallocated arrays and checks plain floats: small numpy
    # calls (~1 µs each) would cost more than the physics step itself
    rec_q, rec_qd, rec_x, rec_xd = rec["q"], rec["qd"], rec["x"], rec["xd"]
    rec_s, rec_F, rec_tau, rec_tau_ext = rec["s"], rec["F"], rec["tau"], rec["tau_ext"]
    term_rows = [(terms[key], key) for key in controller.term_names]
    x_des_f = x_des.tolist()
    # --- measurement quantization and control delay (plant effects; kept in one place)
    q_step, x_step = float(quantization[0]), float(quantization[1])
    delay = int(control_delay)
    in_flight = np.zeros((max(delay, 1), 2))  # ring: the command computed at k - d sits at k % d
    # ---
    k = 0
    try:
        for k in range(n):
            while pending and due(pending[0], t[k]):
                ev = pending.pop(0)
                plant.set_payload(ev.payload)
                if ev.update_nominal:
                    controller.set_nominal_payload(ev.payload)
                log.append(event_record(ev, t[k], k))
            obs = plant.observe()
            q, qd, x, xd = obs.q, obs.qd, obs.x, obs.xd
            if not _finite(q, qd):
                status, message = "failed", failure_message("non-finite state", t[k])
                break
            rec_q[k], rec_qd[k], rec_x[k], rec_xd[k] = q, qd, x, xd
            ex, ey = x[0] - x_des_f[k][0], x[1] - x_des_f[k][1]  # true error, before noise
            if sensor_noise is not None:
                x, xd = x + sensor_noise[k, 0], xd + sensor_noise[k, 1]
                q, qd = q + sensor_noise[k, 2], qd + sensor_noise[k, 3]
            if q_step > 0.0:
                q = np.round(q / q_step) * q_step
            if x_step > 0.0:
                x = np.round(x / x_step) * x_step
            if feedback == "nominal_fk":
                # the controller's own model, never the truth
                x, xd = controller.nominal.tip(q, qd)
            state[k] = controller.state
            out = controller.step(
                q=q, qd=qd, x=x, xd=xd, x_des=x_des[k], xd_des=xd_des[k], xdd_des=xdd_des[k]
            )
            tau = out.tau if lim is None else np.clip(out.tau, -lim, lim)
            if delay:  # apply the command of step k - d, keep this one for step k + d
                applied = in_flight[k % delay].copy()
                in_flight[k % delay] = tau
                tau = applied
            tau_ext = plant.generalized_force(F_ext[k])
            rec_s[k], rec_F[k], rec_tau[k], rec_tau_ext[k] = out.s, out.F, tau, tau_ext
            for arr, key in term_rows:
                arr[k] = out.terms[key]
            if not _finite(out.tau, out.F):
                status, message = "failed", failure_message("non-finite torque", t[k])
                break
            tau_max = max(abs(out.tau[0]), abs(out.tau[1]))
            if tau_max > max_torque:
                status = "failed"
                message = failure_message("unbounded torque", t[k], tau_max,
                                          max_torque=max_torque)
                break
            err = math.hypot(ex, ey)
            if err > max_error:
                status = "failed"
                message = failure_message("tracking error", t[k], err, max_error=max_error)
                break
            if k == n - 1:
                k = n
                break
            for _ in range(substeps):
                plant.step(tau, tau_ext)
            if progress is not None and k % every == 0:
                progress(k, n)
    except kin.SingularConfiguration as exc:
        status, message = "failed", failure_message("singular", t[k], detail=str(exc))
    except KeyboardInterrupt:
        status, message = "interrupted", failure_message("interrupted", t[k])
    except (FloatingPointError, np.linalg.LinAlgError) as exc:  # numerical, not programming
        status, message = "failed", failure_message("numerical", t[k], detail=str(exc))
    kept = min(k, n) if status != "ok" else n
    if progress is not None:
        progress(n, n)
    return assemble_result(name=name, controller=controller.name, dt=dt, t=t, series=rec,
                           terms=terms, state=state, state_labels=controller.state_labels,
                           status=status, message=message, events=log, kept=kept,
                           info={"substeps": substeps, "feedback": feedback})
