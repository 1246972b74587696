"""The readable closed loop, for every arm: the reference the compiled engines are held to.

``python_loop`` takes plain values (a plant, a law, a trajectory, arrays), never a scenario.
The plant is the true arm in MuJoCo (``afsmc.sim.plant``: the paper's two-link arm from its
parameters, or any arm from an MJCF); the law reads its own nominal model
(``afsmc.arm.task_model``). n joints, m task axes. At each control step k (t_k = k dt):
  1. apply the payload events due at t_k (to the plant; to the law's nominal model too when the
     event says ``update_nominal``);
  2. observe the plant: joint state and tool sensor (plus seeded sensor noise, then the
     quantization of joint_position and tip_position to multiples of their resolution; or,
     with ``feedback: nominal_fk``, the tool point from the law's nominal kinematics of q);
  3. the law computes F_k (m,) and tau_k = J_hat^T F_k (+ the posture term for n > m) (n,) from
     the measurement and X_d(t_k);
  4. tau_k is clipped to the torque limits; with a ``control_delay`` of d periods the torque
     applied over [t_k, t_k+1] is the one computed at step k - d, and zero for k < d (no
     command has reached the actuators yet: they output nothing, as a driver does before its
     first command); tau_ext_k = J_true^T F_ext(t_k), F_ext = -T_dX;
  5. the plant advances ``substeps`` physics steps of dt / substeps with both held constant.
A non-finite value, a singular configuration, a commanded torque above ``max_torque`` (before
limits: a law that asks for it has lost the arm), or a tracking error beyond ``max_error``
ends the run with status "failed"; Ctrl-C ends it with status "interrupted". No exception
escapes from the plant or the controller: what was recorded is returned. The steps where the
pseudo-inverse of M_x acted (near a singular pose of an arm with a null space) are counted in
``info["regularised_steps"]`` and logged once as a warning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm import orientation as ori
from afsmc.control.base import TaskSpaceController
from afsmc.sim.outcome import PayloadEvent, assemble_result, due, event_record, failure_message
from afsmc.sim.result import SERIES, EventRecord, RunResult
from afsmc.sim.tool_orientation import quats_of
from afsmc.sim.trajectories import Trajectory

__all__ = ["FEEDBACK_MODES", "JOINT_SERIES", "python_loop"]

FEEDBACK_MODES = ("sensor", "nominal_fk")
#: the series of joint space (n wide); the others are of task space (m wide)
JOINT_SERIES = ("q", "qd", "tau", "tau_ext")


def python_loop(
    *,
    plant: Any,
    controller: TaskSpaceController,
    trajectory: Trajectory,
    duration: float,
    dt: float,
    q0: np.ndarray,
    qd0: np.ndarray,
    T_dX: np.ndarray | None = None,
    sensor_noise: np.ndarray | Sequence[np.ndarray] | None = None,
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
    """Run the closed loop for ``duration`` s at control period ``dt`` s (module docstring).

    T_dX: task-space disturbance per control step (N), (N, m), N = round(duration/dt) + 1.
    sensor_noise: (x, xd, q, qd) noise per step added to what the controller measures, widths
    (m, m, n, n); the paper arm's (N, 4, 2) array is the same four. torque_limit: (n,) N m.
    control_delay: whole control periods between computing a torque and applying it (the
    recorded ``tau`` is the applied one). quantization: (joint_position rad, tip_position m)
    resolutions of the measurement, 0 = none. The series keep the true state.
    """
    if feedback not in FEEDBACK_MODES:
        raise ValueError(f"feedback must be one of {FEEDBACK_MODES}")
    nj, m = controller.n, controller.m
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    x_des, xd_des, xdd_des = trajectory.sample(t)
    frames = trajectory.frames(t) if hasattr(trajectory, "frames") else None  # a pose task
    axis_frame = getattr(trajectory, "axis_frame", None)  # a pointed axis's Q
    tool_R = None if frames is None else np.zeros((n, 3, 3))  # the true tool's, per step
    F_ext = -(np.zeros((n, m)) if T_dX is None else np.asarray(T_dX, dtype=float))
    rec = {key: np.zeros((n, nj if key in JOINT_SERIES else m)) for key in SERIES}
    rec["x_des"][:], rec["xd_des"][:], rec["F_ext"][:] = x_des, xd_des, F_ext
    terms = {key: np.zeros((n, m)) for key in controller.term_names}
    if nj > m:
        terms["nullspace"] = np.zeros((n, nj))
    state = np.zeros((n, controller.state.size))
    noise = None if sensor_noise is None else (
        tuple(np.asarray(sensor_noise)[:, i] for i in range(4))
        if isinstance(sensor_noise, np.ndarray) else tuple(sensor_noise))
    sigma = np.full(n, np.nan)
    pending = sorted(events, key=lambda ev: ev.t)
    log: list[EventRecord] = []
    status, message, regularised = "ok", "", 0
    lim = None if torque_limit is None or np.all(np.isinf(torque_limit)) else np.asarray(
        torque_limit, dtype=float)
    every = max(1, n // 100)
    # measurement quantization and control delay (plant effects; kept in one place)
    q_step, x_step = float(quantization[0]), float(quantization[1])
    delay = int(control_delay)
    in_flight = np.zeros((max(delay, 1), nj))  # ring: the command computed at k - d at k % d

    controller.reset()
    plant.reset(np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float))
    rec_q, rec_qd, rec_x, rec_xd = rec["q"], rec["qd"], rec["x"], rec["xd"]
    rec_s, rec_F, rec_tau, rec_tau_ext = rec["s"], rec["F"], rec["tau"], rec["tau_ext"]
    term_rows = [(terms[key], key) for key in terms]
    x_des_f = x_des.tolist()
    k = 0
    try:
        for k in range(n):
            while pending and due(pending[0], t[k]):
                ev = pending.pop(0)
                plant.set_payload(ev.payload)
                if ev.update_nominal:
                    controller.set_nominal_payload(ev.payload)
                log.append(event_record(ev, t[k], k))
            q, qd, x, xd = plant.observe()
            if not math.isfinite(float(np.sum(q)) + float(np.sum(qd))):
                status, message = "failed", failure_message("non-finite state", t[k])
                break
            if frames is not None:  # the tool's orientation in the task's coordinates
                R_true, omega = plant.tool_frame()
                tool_R[k] = R_true
                e_o, rate = trajectory.measure(R_true, omega, frames[k])
                x, xd = np.concatenate([x, e_o]), np.concatenate([xd, rate])
            rec_q[k], rec_qd[k], rec_x[k], rec_xd[k] = q, qd, x, xd
            # the tracking error of the tool point (m), before the noise
            err = math.hypot(*[x[a] - x_des_f[k][a] for a in range(min(m, 3))])
            if noise is not None:
                x, xd = x + noise[0][k], xd + noise[1][k]
                q, qd = q + noise[2][k], qd + noise[3][k]
            if q_step > 0.0:
                q = np.round(q / q_step) * q_step
            if x_step > 0.0:
                x = np.round(x / x_step) * x_step
            if feedback == "nominal_fk":  # the controller's own model, never the truth
                x, xd = controller.nominal.tip(q, qd)  # type: ignore[attr-defined]
                if frames is not None:
                    e_o, rate = trajectory.measure(  # type: ignore[attr-defined]
                        *controller.nominal.tool_frame(q, qd), frames[k])  # type: ignore[attr-defined]
                    x, xd = np.concatenate([x, e_o]), np.concatenate([xd, rate])
            state[k] = controller.state
            if axis_frame is not None:  # a pointed axis's rows are in the target's frame
                controller.nominal.set_target(frames[k])  # type: ignore[attr-defined]
            tm = controller.model(q, qd)
            if tm.regularised:
                if not regularised:
                    log.append(EventRecord(float(t[k]), k, "warning", "M_x regularised: J M^-1 "
                                           f"J^T has a singular value below {controller.rcond:g}"
                                           " x its largest (near a singular pose)", "warning"))
                regularised += 1
            sigma[k] = tm.sigma_min
            out = controller.step(q=q, qd=qd, x=x, xd=xd, x_des=x_des[k], xd_des=xd_des[k],
                                  xdd_des=xdd_des[k], model=tm)
            tau = out.tau if lim is None else np.clip(out.tau, -lim, lim)
            if delay:  # apply the command of step k - d, keep this one for step k + d
                applied = in_flight[k % delay].copy()
                in_flight[k % delay] = tau
                tau = applied
            F_k = F_ext[k] if axis_frame is None else np.concatenate(  # torques across the axis
                [F_ext[k][:3], ori.pointing_rows(R_true, frames[k], axis_frame).T
                 @ F_ext[k][3:]])
            tau_ext = plant.generalized_force(F_k)
            rec_s[k], rec_F[k], rec_tau[k], rec_tau_ext[k] = out.s, out.F, tau, tau_ext
            for arr, key in term_rows:
                arr[k] = out.terms[key]
            if not math.isfinite(float(np.sum(out.tau)) + float(np.sum(out.F))):
                status, message = "failed", failure_message("non-finite torque", t[k])
                break
            tau_max = float(np.abs(out.tau).max())
            if tau_max > max_torque:
                status = "failed"
                message = failure_message("unbounded torque", t[k], tau_max,
                                          max_torque=max_torque)
                break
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
    info: dict[str, Any] = {"substeps": substeps, "feedback": feedback}
    if np.isfinite(sigma[:max(kept, 1)]).any():  # a model that measures its conditioning
        info.update(regularised_steps=regularised,
                    sigma_min=float(np.nanmin(sigma[:max(kept, 1)])))
    if frames is not None:  # the measured and desired orientations (ORIENTATION_SERIES)
        rec.update(orientation=quats_of(tool_R), orientation_des=quats_of(frames))
    return assemble_result(name=name, controller=controller.name, dt=dt, t=t, series=rec,
                           terms=terms, state=state, state_labels=controller.state_labels,
                           status=status, message=message, events=log, kept=kept, info=info)
