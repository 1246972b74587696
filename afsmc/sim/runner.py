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
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.params import Payload
from afsmc.control.base import TaskSpaceController
from afsmc.sim.plant import Plant
from afsmc.sim.result import SERIES, EventRecord, RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = ["FEEDBACK_MODES", "PayloadEvent", "simulate"]

FEEDBACK_MODES = ("sensor", "nominal_fk")


@dataclass(frozen=True)
class PayloadEvent:
    """At time ``t`` (s) grasp ``payload`` (or release, payload None).

    ``update_nominal``: also tell the controller's nominal model (default: it does not know).
    """

    t: float
    payload: Payload | None
    update_nominal: bool = False

    @property
    def kind(self) -> str:
        return "grasp" if self.payload is not None else "release"

    def describe(self) -> str:
        if self.payload is None:
            return "release payload"
        p = self.payload
        return (
            f"grasp payload m = {p.mass:g} kg, contact point offset "
            f"({p.offset[0]:g}, {p.offset[1]:g}) m from the link-2 tip"
            + (" (nominal model updated)" if self.update_nominal else "")
        )


def _finite(a: np.ndarray, b: np.ndarray) -> bool:
    """Every entry of two (2,) vectors is finite: their sum is not if one entry is not (and
    finite entries cannot overflow it: they are bounded far below 1e308 by max_torque)."""
    return math.isfinite(a[0] + a[1] + b[0] + b[1])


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
) -> RunResult:
    """Run the closed loop for ``duration`` s at control period ``dt`` s; returns a RunResult.

    T_dX: task-space disturbance per control step (N), shape (N, 2), N = round(duration/dt) + 1.
    sensor_noise: (N, 4, 2) additive noise on [x, xd, q, qd] of the measurement.
    torque_limit: (2,) N m, |tau_i| <= limit_i. feedback: "sensor" (tip sensor) or "nominal_fk"
    (X from the joint angles through the controller's nominal kinematics).
    control_delay: whole control periods between computing a torque and applying it (the
    recorded ``tau`` is the applied one). quantization: (joint_position rad, tip_position m)
    resolutions of the measurement, 0 = none.
    """
    if feedback not in FEEDBACK_MODES:
        raise ValueError(f"feedback must be one of {FEEDBACK_MODES}")
    fk_params = controller.nominal  # nominal_fk: the controller's own model, never the truth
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
            while pending and pending[0].t <= t[k] + 1e-12:
                ev = pending.pop(0)
                plant.set_payload(ev.payload)
                if ev.update_nominal:
                    controller.set_nominal_payload(ev.payload)
                data = {} if ev.payload is None else {"mass": ev.payload.mass,
                                                      "offset": list(ev.payload.offset)}
                log.append(EventRecord(float(t[k]), k, ev.kind, ev.describe(), data=data))
            obs = plant.observe()
            q, qd, x, xd = obs.q, obs.qd, obs.x, obs.xd
            if not _finite(q, qd):
                status, message = "failed", f"non-finite state at t = {t[k]:.4f} s"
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
                x = kin.tip_position(q, fk_params, controller.nominal_payload)
                xd = kin.jacobian(q, fk_params, controller.nominal_payload) @ qd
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
                status, message = "failed", f"non-finite torque at t = {t[k]:.4f} s"
                break
            tau_max = max(abs(out.tau[0]), abs(out.tau[1]))
            if tau_max > max_torque:
                status = "failed"
                message = (f"unbounded torque |tau| = {tau_max:.3g} N m > "
                           f"{max_torque:g} N m at t = {t[k]:.4f} s (near the singularity?)")
                break
            err = math.hypot(ex, ey)
            if err > max_error:
                status = "failed"
                message = (
                    f"tracking error {err:.3g} m exceeds {max_error:g} m at "
                    f"t = {t[k]:.4f} s: the arm left the path"
                )
                break
            if k == n - 1:
                k = n
                break
            for _ in range(substeps):
                plant.step(tau, tau_ext)
            if progress is not None and k % every == 0:
                progress(k, n)
    except kin.SingularConfiguration as exc:
        status, message = "failed", f"singular configuration at t = {t[k]:.4f} s: {exc}"
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted at t = {t[k]:.4f} s"
    except (FloatingPointError, np.linalg.LinAlgError) as exc:  # numerical, not programming
        status, message = "failed", f"numerical failure at t = {t[k]:.4f} s: {exc}"
    kept = min(k, n) if status != "ok" else n
    rec["e"][:kept] = rec_x[:kept] - x_des[:kept]  # e = X - X_d (14), true tip, in bulk
    level = "info" if status == "ok" else "error"
    log.append(
        EventRecord(
            float(t[min(kept, n - 1)]),
            kept,
            "status",
            f"{status}: {message}" if message else status,
            level,
        )
    )
    result = RunResult(
        name=name,
        controller=controller.name,
        dt=dt,
        t=t,
        series=rec,
        terms=terms,
        state=state,
        state_labels=controller.state_labels,
        status=status,
        message=message,
        events=log,
        info={"substeps": substeps, "feedback": feedback, "control_delay": delay},
    )
    if progress is not None:
        progress(n, n)
    return result if kept == n else result.truncated(kept)
