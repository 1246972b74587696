"""A log against Pinocchio, using nothing but the log (``afsmc validate``): every check of an
arm from an MJCF (``validate_arm_log``), and the paper arm's independent model check beside its
closed forms (``paper_arm_pinocchio``).

Pinocchio is built from the log's own ``model.xml`` (``afsmc.check.pinocchio_model``), once per
payload the run held (the payload body edited in the attached model, as the plant did). Checks:

- model: ``model`` (M, bias, tool Jacobian, relative) and ``forward_dynamics`` (MuJoCo's qacc
  under the logged tau and tau_ext against Pinocchio's ABA, the unexplained force relative) at
  up to 400 logged states, with the payload held at each;
- log: ``tip_sensor`` (the logged tool point against Pinocchio's forward kinematics, m) and
  ``tau_ext`` (the logged tau_ext against J_pin^T F_ext, N m);
- dynamic: ``replay_q``, ``replay_qd``: from each logged state, one step of the model's
  integrator on Pinocchio's dynamics under the logged tau and tau_ext (held over the step, as
  the plant holds them; joint damping added): classical RK4 of ABA, or MuJoCo's semi-implicit
  Euler with implicit damping, (M + h D) a = u - D v - b from CRBA and RNEA; it must land on
  the next logged state; not applicable to a thinned log or an implicit integrator.
  ``trajectory_q``, ``trajectory_tip``, ``trajectory_tau``: the attached scenario rerun,
  compared at the logged times (``trajectory=False`` skips it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from afsmc.arm.chain import ArmSource, Chain
from afsmc.arm.estimate import Payload3, set_payload
from afsmc.arm.mjcf import exact_xml
from afsmc.check.checks import Check, ValidationReport
from afsmc.check.pinocchio_model import PINOCCHIO_TOLERANCE, PinocchioArm
from afsmc.errors import UserError
from afsmc.log import LogData
from afsmc.scenario.schema import Scenario
from afsmc.scenario.sources import MJCF_ARM
from afsmc.sim.events import is_due
from afsmc.sim.joint_limits import limit_acting
from afsmc.sim.plant import rk4_step

__all__ = ["ARM_TOLERANCES", "paper_arm_pinocchio", "validate_arm_log"]

ARM_TOLERANCES = {"model": PINOCCHIO_TOLERANCE, "forward_dynamics": PINOCCHIO_TOLERANCE,
                  "tip_sensor": 1e-12, "tau_ext": 1e-9, "orientation": 1e-10, "replay_q": 1e-12,
                  "replay_qd": 1e-9,
                  "trajectory_t": 1e-9, "trajectory_q": 1e-8, "trajectory_tip": 1e-8,
                  "trajectory_tau": 1e-5}
MODEL_STATES = 400


def _payload(spec) -> Payload3 | None:
    return MJCF_ARM.payload(spec)


def _held(scn: Scenario, t: np.ndarray) -> list[Payload3 | None]:
    """The payload held over [t_k, t_k+1] at each logged row."""
    events = sorted(scn.plant.events, key=lambda ev: ev.t)
    out, now, i = [], _payload(scn.plant.payload), 0
    for tk in t:
        while i < len(events) and is_due(events[i].t, float(tk)):
            now, i = _payload(events[i].grasp), i + 1
        out.append(now)
    return out


class _Models:
    """MuJoCo and Pinocchio of the attached model, per payload held."""

    def __init__(self, model_xml: str, tool: str, joints: tuple[str, ...] | None) -> None:
        self.xml, self.tool, self.joints = model_xml, tool, joints
        self.cache: dict[Payload3 | None, tuple[mujoco.MjModel, Chain, PinocchioArm]] = {}

    def of(self, payload: Payload3 | None):
        if payload not in self.cache:
            spec = mujoco.MjSpec.from_string(self.xml)
            set_payload(spec, ArmSource("log", Path("model.xml"), self.tool), payload)
            xml = exact_xml(spec)
            model = mujoco.MjModel.from_xml_string(xml)
            chain = Chain.of(model, self.tool, self.joints, where="model.xml")
            self.cache[payload] = (model, chain, PinocchioArm.build(xml, chain))
        return self.cache[payload]


def _check(name: str, kind: str, res: np.ndarray, detail: str) -> Check:
    return Check(name, kind, float(res.max()), float(np.percentile(res, 99)),
                 ARM_TOLERANCES[name], detail)


def validate_arm_log(data: LogData, scn: Scenario, *, name: str = "log",
                     trajectory: bool = True) -> ValidationReport:
    import pinocchio as pin

    if not data.model_xml:
        raise UserError(f"{name}: the log has no model.xml attachment")
    r = data.result
    every = int(r.info.get("every", 1))  # type: ignore[call-overload]
    arm = scn.plant.arm
    tool = arm.tool if not isinstance(arm, str) else "tool"
    joints = None if isinstance(arm, str) or arm.joints is None else tuple(arm.joints)
    models = _Models(data.model_xml, tool, joints)
    held = _held(scn, r.t)
    _, chain0, _ = models.of(held[0])
    axes = list(chain0.axes)
    pose = scn.task != "position"  # the logged x: the tool point, then its orientation's
    if pose:  # coordinates (a pose's log(R R_d^T), a pointed axis's e_p)
        from afsmc.arm.orientation import matrix_of_quat, pointing_rows
        from afsmc.scenario.build import make_trajectory

        path = make_trajectory(scn.trajectory, 5 if scn.task_axis else 6, scn.task_axis)
        frames, Q = path.frames(r.t), path.axis_frame  # type: ignore[attr-defined]
    rows = np.unique(np.linspace(0, r.steps - 1, min(MODEL_STATES, r.steps)).astype(int))
    # where a joint's limit constraint acted, MuJoCo's constraint force (which Pinocchio's ABA
    # has no counterpart of) moved the arm too: those states are left out of the dynamics
    acting = limit_acting(models.of(held[0])[0], chain0.joints, r.q)
    fd_rows = rows[~acting[rows]]
    res = {k: np.zeros(r.steps) for k in ("model", "fd", "tip", "tau_ext", "orientation")}
    for k in range(r.steps):
        model, chain, pa = models.of(held[k])
        pm, pd = pa.pin_model, pa.pin_model.createData()
        q, v = r.q[k], r.qd[k]
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        x = pd.oMf[pa.tool_frame].translation[axes]
        res["tip"][k] = np.abs(x - r.x[k][:len(axes)]).max()
        R_pin = pd.oMf[pa.tool_frame].rotation
        if pose:  # the logged orientation error, recomputed from Pinocchio's tool frame, and
            e_o = path.measure(R_pin, np.zeros(3), frames[k])[0]  # type: ignore[attr-defined]
            res["orientation"][k] = np.abs(e_o - r.x[k][3:]).max()  # the logged orientations
            if "orientation" in r.series:  # (measured and desired) as rotations
                res["orientation"][k] = max(
                    res["orientation"][k],
                    np.abs(matrix_of_quat(r.series["orientation"][k]) - R_pin).max(),
                    np.abs(matrix_of_quat(r.series["orientation_des"][k]) - frames[k]).max())
        pin.computeJointJacobians(pm, pd, q)
        J = np.reshape(pin.getFrameJacobian(pm, pd, pa.tool_frame,
                                            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
                       (6, pm.nv))[[*axes, 3, 4, 5] if pose else axes]
        if pose and Q is not None:  # a pointed axis's rows: T J_r (R_d's pointing frame)
            J = np.vstack([J[:3], pointing_rows(R_pin, frames[k], Q) @ J[3:]])
        res["tau_ext"][k] = np.abs(J.T @ r.F_ext[k] - r.tau_ext[k]).max()
        if k in rows:
            res["model"][k], res["fd"][k] = _model_at(model, chain, pa, q, v, r.tau[k],
                                                      r.tau_ext[k])
            if acting[k]:
                res["fd"][k] = 0.0
    checks = [
        _check("model", "model", res["model"][rows], "M, bias, J: Pinocchio against the "
               "attached MuJoCo model at the logged states (relative)"),
        _check("forward_dynamics", "model", res["fd"][fd_rows if len(fd_rows) else rows],
               "MuJoCo qacc under the logged torques against Pinocchio's ABA (relative)"
               + _left_out(acting[rows])),
        _check("tip_sensor", "log", res["tip"], "logged tool point against Pinocchio's x(q) (m)"),
        _check("tau_ext", "log", res["tau_ext"], "logged tau_ext against J_pin^T F_ext (N m)"),
    ]
    if pose:
        checks.append(_check("orientation", "log", res["orientation"], "logged orientation "
                             "error against " + ("e_p of the pointed axis" if Q is not None
                                                 else "log(R_pin R_d^T)")
                             + " of Pinocchio's tool frame (rad), the logged tool and target "
                             "orientations against R_pin and R_d"))
    checks += _replay(r, models, held, every, acting)
    if not trajectory:
        checks += [Check.skipped(n, "dynamic", ARM_TOLERANCES[n], "--no-rerun")
                   for n in ("trajectory_t", "trajectory_q", "trajectory_tip", "trajectory_tau")]
    else:
        engine = r.info.get("arm_engine")  # a log without it: the readable loop made it
        checks += _rerun(scn, r, every, engine if engine in ("compiled", "readable")
                         else "readable")
    return ValidationReport(name, checks, ["independent model: Pinocchio " + pin.__version__])


def _model_at(model, chain, pa: PinocchioArm, q, v, tau, tau_ext) -> tuple[float, float]:
    """(M, bias, J residual; forward-dynamics residual) at one logged state."""
    import pinocchio as pin

    pm, pd = pa.pin_model, pa.pin_model.createData()
    d = mujoco.MjData(model)
    d.qpos[chain.qpos], d.qvel[chain.dof] = q, v
    d.ctrl[chain.actuator] = tau / chain.gear
    d.qfrc_applied[chain.dof] = tau_ext
    mujoco.mj_forward(model, d)
    nv = model.nv
    M = np.zeros((nv, nv))
    mujoco.mj_fullM(model, d, M)
    Mp = np.reshape(pin.crba(pm, pd, q), (nv, nv))
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    h = pin.rnea(pm, pd, q, v, np.zeros(nv)) + pm.damping * v
    jacp = np.zeros((3, nv))
    mujoco.mj_jac(model, d, jacp, None, chain.tool_point(d), chain.tool_body)
    pin.computeJointJacobians(pm, pd, q)
    Jp = np.reshape(pin.getFrameJacobian(pm, pd, pa.tool_frame,
                                         pin.ReferenceFrame.LOCAL_WORLD_ALIGNED), (6, nv))[:3]
    model_res = max(np.abs(M - Mp).max() / np.abs(M).max(),
                    np.abs(d.qfrc_bias - d.qfrc_passive - h).max() / max(np.abs(h).max(), 1.0),
                    np.abs(jacp - Jp).max() / max(np.abs(Jp).max(), 1e-12))
    u = tau + tau_ext
    qdd = pin.aba(pm, pd, q, v, u - pm.damping * v)
    scale = max(np.abs(u).max(), np.abs(h).max(), np.abs(M).max() * np.abs(d.qacc).max(), 1.0)
    return float(model_res), float(np.abs(M @ (d.qacc - qdd)).max() / scale)


def _left_out(acting: np.ndarray) -> str:
    """What a dynamics check says of the states a joint limit acted at, which it leaves out."""
    return (f"; {int(acting.sum())} of {len(acting)} states left out: a joint limit acted there"
            if acting.any() else "")


def _replay(r, models: _Models, held, every: int, acting: np.ndarray) -> list[Check]:
    import pinocchio as pin

    names = {"replay_q": "one step of the model's integrator on Pinocchio from each logged "
                         "state (rad)",
             "replay_qd": "the same, joint velocities (rad/s)"}
    if every > 1:
        why = f"log.every = {every}: the torques between logged rows are unknown"
        return [Check.not_applicable(n, "dynamic", ARM_TOLERANCES[n], why, d)
                for n, d in names.items()]
    dt = float(r.info.get("control_dt", r.dt))
    model0 = models.of(held[0])[0]
    integrator = int(model0.opt.integrator)
    h = float(model0.opt.timestep)  # the physics step: dt / substeps
    substeps = max(1, round(dt / h))
    if integrator not in (int(mujoco.mjtIntegrator.mjINT_EULER),
                          int(mujoco.mjtIntegrator.mjINT_RK4)):
        why = "the model's integrator is implicit: the replay steps Euler and RK4"
        return [Check.not_applicable(n, "dynamic", ARM_TOLERANCES[n], why, d)
                for n, d in names.items()]
    res_q, res_qd = np.zeros(r.steps - 1), np.zeros(r.steps - 1)
    for k in range(r.steps - 1):
        _, _, pa = models.of(held[k])
        pm, pd = pa.pin_model, pa.pin_model.createData()
        u = r.tau[k] + r.tau_ext[k]
        if integrator == int(mujoco.mjtIntegrator.mjINT_RK4):

            def accel(q, v, u, pm=pm, pd=pd):
                return pin.aba(pm, pd, q, v, u - pm.damping * v)

            q, qd = r.q[k], r.qd[k]
            for _ in range(substeps):
                q, qd = rk4_step(accel, q, qd, u, h)
        else:  # MuJoCo's semi-implicit Euler, damping implicit: (M + h D) a = u - D v - b
            q, qd = r.q[k], r.qd[k]
            nv = pm.nv
            for _ in range(substeps):
                M = np.reshape(pin.crba(pm, pd, q), (nv, nv))
                M = np.triu(M) + np.triu(M, 1).T + h * np.diag(pm.damping)
                a = np.linalg.solve(M, u - pm.damping * qd
                                    - pin.rnea(pm, pd, q, qd, np.zeros(nv)))
                qd = qd + h * a
                q = q + h * qd
        res_q[k] = np.abs(q - r.q[k + 1]).max()
        res_qd[k] = np.abs(qd - r.qd[k + 1]).max()
    free = ~(acting[:-1] | acting[1:])  # a step that starts or ends on a limit: left out
    if not free.any():
        why = "a joint limit acted at every logged step"
        return [Check.not_applicable(n, "dynamic", ARM_TOLERANCES[n], why, d)
                for n, d in names.items()]
    return [_check("replay_q", "dynamic", res_q[free], names["replay_q"] + _left_out(~free)),
            _check("replay_qd", "dynamic", res_qd[free], names["replay_qd"] + _left_out(~free))]


def _rerun(scn: Scenario, r, every: int, engine: str) -> list[Check]:
    """The scenario rerun on the loop that made the log (``engine``: its metadata's
    ``arm_engine``): the compiled and the readable loop agree to rounding, not to the bit."""
    from afsmc.scenario.build import run

    again = run(scn, engine=engine)
    idx = np.arange(r.steps) * every
    if again.steps <= idx[-1]:
        return [Check("trajectory_q", "dynamic", float("inf"), None, ARM_TOLERANCES[
            "trajectory_q"], f"the rerun ended after {again.steps} steps: {again.message}")]
    out = [_check("trajectory_t", "dynamic", np.abs(again.t[idx] - r.t),
                  "the scenario rerun in MuJoCo: logged times (s)")]
    for name, key, what in (("trajectory_q", "q", "joint angles (rad)"),
                            ("trajectory_tip", "x", "tool point (m)"),
                            ("trajectory_tau", "tau", "applied torques (N m)")):
        res = np.abs(again.series[key][idx] - r.series[key]).max(axis=1)
        out.append(_check(name, "dynamic", res, f"the scenario rerun in MuJoCo: {what}"))
    return out


def paper_arm_pinocchio(model_xml: str, params, r, held, rows) -> Check:
    """The paper arm's log against Pinocchio too (beside the closed forms): M, bias, the tool
    Jacobian and the forward dynamics under the logged torques at the logged ``rows``, with
    the payload each was logged under (``held``: the paper arm's ``Payload`` per row)."""
    from afsmc.arm.mjcf import set_spec_payload
    from afsmc.check.pinocchio_model import PinocchioError

    name = "pinocchio"
    what = "Pinocchio from the attached model: M, bias, J, qacc vs MuJoCo at logged states (rel.)"
    worst = 0.0
    by_payload: dict[Any, list[int]] = {}
    for k in rows:
        by_payload.setdefault(held[k], []).append(int(k))
    try:
        for payload, ks in by_payload.items():
            spec = mujoco.MjSpec.from_string(model_xml)
            set_spec_payload(spec, params, payload)
            xml = exact_xml(spec)
            model = mujoco.MjModel.from_xml_string(xml)
            chain = Chain.of(model, "tool", where="model.xml")
            pa = PinocchioArm.build(xml, chain)
            for k in ks:
                worst = max(worst, *_model_at(model, chain, pa, r.q[k], r.qd[k], r.tau[k],
                                              r.tau_ext[k]))
    except PinocchioError as exc:
        return Check.not_applicable(name, "model", PINOCCHIO_TOLERANCE, str(exc), what)
    return Check(name, "model", worst, None, PINOCCHIO_TOLERANCE, what)
