"""Any arm in MuJoCo, closed by an arm law on its nominal model: the plant and the loop.

``ArmPlant`` is the true arm of an ``ArmSource`` (its MJCF with the payload at the tool);
``simulate_arm`` is the readable loop of ``runner`` for n joints and m task axes. At each
control step k (t_k = k dt):
  1. apply the payload events due at t_k (to the plant; to the nominal model too when the event
     says ``update_nominal``);
  2. observe q, qd and the tool point x, xd = J_true qd (the tool sensor), plus seeded sensor
     noise for the controller (the record keeps the truth);
  3. the nominal model (``NominalArm``: MuJoCo on the nominal MJCF at the measured state) gives
     J_hat, M_x_hat, H_x_hat; the law gives F (m,) and tau = J_hat^T F + the posture term (n,);
  4. tau is clipped to the torque limits (the scenario's, and the ctrlrange of the file's
     motors, so that the logged torque is the applied one); tau_ext = J_true^T F_ext(t_k);
  5. the plant advances one physics step (RK4 if the file says so) with both held.
A non-finite value, a torque above ``max_torque`` or a tracking error beyond ``max_error`` ends
the run as "failed", Ctrl-C as "interrupted"; what was recorded is returned. The steps where the
pseudo-inverse of M_x acted are counted in ``info["regularised_steps"]`` and logged as a warning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from afsmc.arm.chain import ArmError, ArmSource, Chain
from afsmc.arm.estimate import Payload3, arm_spec, place_payload
from afsmc.arm.mjcf import exact_xml
from afsmc.arm.task_model import NominalArm
from afsmc.control.base import TaskSpaceController
from afsmc.sim.events import is_due
from afsmc.sim.outcome import assemble_result, failure_message
from afsmc.sim.result import EventRecord, RunResult
from afsmc.sim.trajectories import Trajectory

__all__ = ["ArmEvent", "ArmPlant", "simulate_arm"]


@dataclass(frozen=True)
class ArmEvent:
    """At time ``t`` (s) grasp ``payload`` (None: release); ``update_nominal``: the controller's
    model learns of it too."""

    t: float
    payload: Payload3 | None
    update_nominal: bool = False

    def describe(self) -> str:
        if self.payload is None:
            return "release the payload"
        o = self.payload.offset
        return (f"grasp {self.payload.mass:g} kg at ({o[0]:g}, {o[1]:g}, {o[2]:g}) m in the "
                "tool frame")

    def record(self, t_k: float, k: int) -> EventRecord:
        """The event as applied at control step k (t_k, s)."""
        return EventRecord(t_k, k, "grasp" if self.payload else "release", self.describe(),
                           data={} if self.payload is None else {
                               "mass": self.payload.mass, "offset": list(self.payload.offset)})


class ArmPlant:
    """The true arm in MuJoCo: ``source``'s MJCF with ``payload`` at the tool."""

    def __init__(self, source: ArmSource, *, timestep: float,
                 payload: Payload3 | None = None) -> None:
        self.source = source
        self.payload = payload
        self.spec = arm_spec(source, payload=payload, timestep=timestep)
        try:
            self.model = self.spec.compile()
        except ValueError as exc:
            raise ArmError(f"{source.mjcf}: MuJoCo cannot compile it: "
                           f"{' '.join(str(exc).split())}") from None
        self.chain = Chain.of(self.model, source.tool, source.joints, where=str(source.mjcf))
        self.data = mujoco.MjData(self.model)
        self.timestep = float(self.model.opt.timestep)
        ch, m = self.chain, self.model
        #: |tau| the motors can apply (N m): gear x ctrlrange where the file limits ctrl
        self.ctrl_limit = np.where(m.actuator_ctrllimited[ch.actuator].astype(bool),
                                   np.abs(ch.gear) * np.abs(m.actuator_ctrlrange[ch.actuator]).min(
                                       axis=1), np.inf)

    @property
    def model_xml(self) -> str:
        """The model as compiled at the start (payload held from t = 0), full precision."""
        return exact_xml(self.spec)

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.chain.qpos], self.data.qvel[self.chain.dof] = q, qd
        mujoco.mj_forward(self.model, self.data)

    def observe(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q, qd (n,), the tool point x (m,) and its velocity J qd (m,)."""
        d, ch = self.data, self.chain
        qd = d.qvel[ch.dof].copy()
        return d.qpos[ch.qpos].copy(), qd, ch.tool_position(d), ch.jacobian(self.model, d) @ qd

    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray:
        """J_true^T F_ext (N m) for a force F_ext (N, task axes) at the tool point."""
        return self.chain.jacobian(self.model, self.data).T @ F_ext

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        d, ch = self.data, self.chain
        d.ctrl[ch.actuator] = tau / ch.gear
        d.qfrc_applied[ch.dof] = tau_ext
        mujoco.mj_step(self.model, d)
        mujoco.mj_forward(self.model, d)  # positions and Jacobians at the new state

    def set_payload(self, payload: Payload3 | None) -> None:
        place_payload(self.model, self.data, self.chain.tool, payload)
        self.payload = payload


def simulate_arm(*, plant: ArmPlant, law: TaskSpaceController, nominal: NominalArm, trajectory: Trajectory,
                 duration: float, dt: float, q0: np.ndarray, qd0: np.ndarray,
                 F_ext: np.ndarray | None = None, events: tuple[ArmEvent, ...] = (),
                 torque_limit: np.ndarray | None = None, max_error: float = 0.5,
                 max_torque: float = 1e5, name: str = "run",
                 sensor_noise: tuple[np.ndarray, ...] | None = None) -> RunResult:
    """Run the closed loop (module docstring); series q, qd, tau, tau_ext (N, n) and x, x_des,
    xd, xd_des, e, s, F, F_ext (N, m); the law's terms and ``nullspace`` (N, n).
    ``sensor_noise``: (x, xd, q, qd) noise per step, added to what the controller measures
    (the series keep the true state)."""
    if abs(plant.timestep - dt) > 1e-15:
        raise ValueError(f"dt {dt:g} s: the arm's model steps {plant.timestep:g} s")
    ch = plant.chain
    n_, m = ch.n, ch.m
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    x_des, xd_des, xdd_des = trajectory.sample(t)
    F_ext = np.zeros((n, m)) if F_ext is None else np.asarray(F_ext, dtype=float)
    wide = ("q", "qd", "tau", "tau_ext")
    rec = {k: np.zeros((n, n_ if k in wide else m)) for k in
           ("q", "qd", "x", "x_des", "xd", "xd_des", "e", "s", "F", "tau", "tau_ext", "F_ext")}
    rec["x_des"][:], rec["xd_des"][:], rec["F_ext"][:] = x_des, xd_des, F_ext
    terms = {k: np.zeros((n, m)) for k in law.term_names}
    terms["nullspace"] = np.zeros((n, n_))
    state = np.zeros((n, law.state.size))
    sigma = np.full(n, np.nan)
    pending = sorted(events, key=lambda ev: ev.t)
    log: list[EventRecord] = []
    status, message, regularised, k = "ok", "", 0, 0
    lim = plant.ctrl_limit if torque_limit is None else np.minimum(
        np.asarray(torque_limit, dtype=float), plant.ctrl_limit)
    lim = None if np.all(np.isinf(lim)) else lim
    law.reset()
    plant.reset(np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float))
    try:
        for k in range(n):
            while pending and is_due(pending[0].t, t[k]):
                ev = pending.pop(0)
                plant.set_payload(ev.payload)
                if ev.update_nominal:
                    nominal.set_payload(ev.payload)
                log.append(ev.record(float(t[k]), k))
            q, qd, x, xd = plant.observe()
            if not np.all(np.isfinite(q)) or not np.all(np.isfinite(qd)):
                status, message = "failed", failure_message("non-finite state", t[k])
                break
            rec["q"][k], rec["qd"][k], rec["x"][k], rec["xd"][k] = q, qd, x, xd
            err = math.dist(x, x_des[k])  # the true error, before the noise
            if sensor_noise is not None:
                x, xd = x + sensor_noise[0][k], xd + sensor_noise[1][k]
                q, qd = q + sensor_noise[2][k], qd + sensor_noise[3][k]
            tm = nominal.at(q, qd)
            sigma[k] = tm.sigma_min
            if tm.regularised:
                if not regularised:
                    log.append(EventRecord(float(t[k]), k, "warning", "M_x regularised: J M^-1 "
                                           f"J^T has a singular value below {nominal.rcond:g} "
                                           "x its largest (near a singular pose)", "warning"))
                regularised += 1
            state[k] = law.state
            out = law.step(q=q, qd=qd, x=x, xd=xd, x_des=x_des[k], xd_des=xd_des[k],
                           xdd_des=xdd_des[k], model=tm)
            tau = out.tau if lim is None else np.clip(out.tau, -lim, lim)
            tau_ext = plant.generalized_force(F_ext[k])
            rec["s"][k], rec["F"][k], rec["tau"][k], rec["tau_ext"][k] = out.s, out.F, tau, tau_ext
            for key, arr in terms.items():
                arr[k] = out.terms.get(key, 0.0)  # no posture term where n = m
            if not np.all(np.isfinite(out.tau)):
                status, message = "failed", failure_message("non-finite torque", t[k])
                break
            tau_max = float(np.abs(out.tau).max())
            if tau_max > max_torque:
                status, message = "failed", failure_message("unbounded torque", t[k], tau_max,
                                                            max_torque=max_torque)
                break
            if err > max_error:
                status, message = "failed", failure_message("tracking error", t[k], err,
                                                            max_error=max_error)
                break
            if k == n - 1:
                k = n
                break
            plant.step(tau, tau_ext)
    except KeyboardInterrupt:
        status, message = "interrupted", failure_message("interrupted", t[k])
    except np.linalg.LinAlgError as exc:
        status, message = "failed", failure_message("numerical", t[k], detail=str(exc))
    kept = min(k, n) if status != "ok" else n
    info: dict[str, object] = {"engine": "arm", "arm_engine": "readable",
                               "arm": plant.source.name, "joints": ch.joints,
                               "task_axes": ch.axes, "regularised_steps": regularised,
                               "sigma_min": float(np.nanmin(sigma[:max(kept, 1)]))}
    return assemble_result(name=name, controller=law.name, dt=dt, t=t, series=rec,
                           terms=terms, state=state, state_labels=law.state_labels,
                           status=status, message=message, events=log, kept=kept, info=info)
