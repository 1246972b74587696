"""The plant: the true arm, simulated by MuJoCo or by the analytic model, behind one interface.

Both plants hold the torque tau (N m) and the external generalized force tau_ext (N m) constant
over a step (zero-order hold), integrate with RK4 at the same time step, and measure the tool
point (the link-2 tip, or the contact point of a grasped payload) with a tip sensor. ``effects``
(``PlantEffects``: rod links, armature, viscous damping, friction loss) are what the true arm has
beyond eq. (1); the analytic plant includes all but friction loss, which it refuses (a
constraint force with no closed form).

Who touches MuJoCo's data: an ``MjData`` is stepped only in ``afsmc/sim``, by this plant (the
readable loop) or by the compiled engine (``engine``, ``batch``: on this plant's model and data
for one run, on a batch model of its own for many). ``afsmc/arm/mjcf`` builds and edits models
(a payload's grasp); ``afsmc/check`` owns its own ``MjData`` to compare MuJoCo's dynamics with
the analytic model; ``afsmc bench`` times a bare ``mj_step`` on a plant's model.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple, Protocol

import mujoco
import numpy as np

from afsmc.arm import chain, estimate
from afsmc.arm import dynamics as dyn
from afsmc.arm import kinematics as kin
from afsmc.arm.mjcf import (
    ModelIds,
    apply_payload,
    batch_model,
    build_spec,
    exact_xml,
    side_by_side,
)
from afsmc.arm.params import ArmParams, Payload, PlantEffects

if TYPE_CHECKING:
    from afsmc.arm.chain import ArmSource
    from afsmc.arm.estimate import Payload3

__all__ = ["BACKENDS", "AnalyticPlant", "MjcfPlant", "MujocoPlant", "Observation", "Plant",
           "make_plant"]

XZ = slice(0, 3, 2)  # world x, z (of a 3-vector) are the task-space x, y
#: what a run's ``info`` says of the two-link arm: its joints, task axes (world x, z) and the
#: frame a payload's offset is measured in (the link-2 tip)
TWO_LINK_INFO = {"joints": ("q1", "q2"), "task_axes": (0, 2), "grasp_frame": "tip"}


class Observation(NamedTuple):
    """Joint state q (rad), qd (rad/s) (n,) and tool sensor x (m), xd (m/s) (m,)."""

    q: np.ndarray
    qd: np.ndarray
    x: np.ndarray
    xd: np.ndarray


class Plant(Protocol):
    """What the runner needs from a plant."""

    true_params: ArmParams
    payload: Payload | None
    timestep: float

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None: ...
    def observe(self) -> Observation: ...
    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray: ...
    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None: ...
    def set_payload(self, payload: Payload | None) -> None: ...


class MujocoPlant:
    """The arm in MuJoCo, compiled from the MJCF file for ``true_params`` (and a payload).

    ``model_xml`` is the model as compiled, for the log. The payload body is always present
    (mass 0 when empty) so a grasp mid-run edits the compiled model in place. Its tool point
    is measured by the tip sensors (``tip_sensors``: MuJoCo's framepos and framelinvel).
    """

    name = family = "two_link_elbow"
    tip_sensors = ("tip_pos", "tip_vel")
    ctrl_limit = None  # its motors have no ctrlrange

    def __init__(
        self, true_params: ArmParams, *, timestep: float, payload: Payload | None = None,
        effects: PlantEffects | None = None,
    ) -> None:
        self.true_params = true_params
        self.timestep = float(timestep)
        self.effects = effects
        self.payload = payload
        self._spec: mujoco.MjSpec | None = None
        self._model: mujoco.MjModel | None = None

    # the model is compiled on first use: a run stepped in a batch model never needs its own
    @property
    def spec(self) -> mujoco.MjSpec:
        if self._spec is None:
            self._spec = build_spec(self.true_params, payload=self.payload,
                                    timestep=self.timestep, effects=self.effects)
        return self._spec

    @property
    def model(self) -> mujoco.MjModel:
        if self._model is None:
            self._model = self.spec.compile()
            self.data = mujoco.MjData(self._model)
            self.ids = ModelIds.of(self._model)
            self.chain = chain.Chain.of(self._model, "tool", ("q1", "q2"), data=self.data)
            self._jacp = np.zeros((3, self._model.nv))
            p, v = self.ids.tip_pos_adr, self.ids.tip_vel_adr
            self._pos = slice(p, p + 3, 2)  # world x, z of the 3-vector sensors (a basic
            # slice: a third of the cost of a fancy index)
            self._vel = slice(v, v + 3, 2)
        return self._model

    @property
    def model_xml(self) -> str:
        """The model as compiled at the start (before any grasp), for the log, at full
        precision (``exact_xml``)."""
        return exact_xml(self.spec)

    def __getattr__(self, name: str):
        if name in ("data", "ids", "chain", "_jacp", "_pos", "_vel"):
            # compiled with the model
            _ = self.model
            return self.__dict__[name]
        raise AttributeError(name)

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        self.data.qvel[:] = qd
        mujoco.mj_forward(self.model, self.data)

    def observe(self) -> Observation:
        d = self.data
        return Observation(
            d.qpos.copy(), d.qvel.copy(), d.sensordata[self._pos].copy(),
            d.sensordata[self._vel].copy()
        )

    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray:
        """tau_ext = J_true(q)^T F_ext for a force F_ext (N) at the tool point (MuJoCo's J)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, None, self.ids.tool_site)
        return self._jacp[XZ].T @ F_ext

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        d = self.data
        d.ctrl[:] = tau
        d.qfrc_applied[:] = tau_ext
        mujoco.mj_step(self.model, d)
        mujoco.mj_forward(self.model, d)  # sensors at the new state

    def set_payload(self, payload: Payload | None) -> None:
        self.place_payload(self.model, self.data, payload)
        self.payload = payload

    def place_payload(self, model: mujoco.MjModel, data: mujoco.MjData,
                      payload: Payload | None, prefix: str = "") -> None:
        """The grasp (or release) edited into ``model``: this plant's own or a batch's, where
        this arm's names carry ``prefix``."""
        apply_payload(model, data, self.true_params, payload, prefix=prefix)

    # what the compiled engine asks before it compiles anything
    dims = (2, 2)  # joints n, task axes m

    @property
    def integrator(self) -> int:
        return int(self.spec.option.integrator)

    def batchable(self) -> str | None:
        """Why this run cannot share a batch model (None: it can)."""
        if self.effects is not None and self.effects != PlantEffects():
            return "plant effects: each run's model is its own (a batch writes masses only)"
        return None

    def batch_signature(self) -> tuple:
        """Runs whose plants share this can be members of one batch model."""
        return (self.name, float(self.true_params.g), self.timestep)

    @staticmethod
    def side_by_side(plants: Sequence[MujocoPlant]) -> mujoco.MjModel:
        """The plants' arms in one model (``mjcf.batch_model``), its constants derived."""
        model = batch_model([(p.true_params, p.payload) for p in plants], plants[0].timestep)
        mujoco.mj_setConst(model, mujoco.MjData(model))
        return model

    def run_info(self, engine: str) -> dict[str, object]:
        """What a run's ``info`` says of this plant (the run's annotations name the arm)."""
        return dict(TWO_LINK_INFO)


class MjcfPlant:
    """Any arm in MuJoCo: ``source``'s MJCF (a shipped arm or a file) with ``payload`` at the
    tool, its tool point measured as J_true qd; n joints, m task axes."""

    tip_sensors = None

    def __init__(self, source: ArmSource, *, timestep: float,
                 payload: Payload3 | None = None) -> None:
        self.source = source
        self.name, self.family = source.name, str(source.mjcf)
        self.payload = self.payload0 = payload
        self.spec = estimate.arm_spec(source, payload=payload, timestep=timestep)
        self._compile()

    def add_effects(self, effects: PlantEffects) -> None:
        """Add joint damping, friction loss and armature (one value per driven joint, in the
        chain's order) to what the file declares, and compile again."""
        estimate.add_joint_effects(self.spec, self.chain.joints, effects)
        self._compile()

    def _compile(self) -> None:
        source = self.source
        try:
            self.model = self.spec.compile()
        except ValueError as exc:
            raise chain.ArmError(f"{source.mjcf}: MuJoCo cannot compile it: "
                                 f"{' '.join(str(exc).split())}") from None
        self.chain = chain.Chain.of(self.model, source.tool, source.joints,
                                    where=str(source.mjcf))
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

    def observe(self) -> Observation:
        """q, qd (n,), the tool point x (m,) and its velocity J qd (m,)."""
        d, ch = self.data, self.chain
        qd = d.qvel[ch.dof].copy()
        return Observation(d.qpos[ch.qpos].copy(), qd, ch.tool_position(d),
                           ch.jacobian(self.model, d) @ qd)

    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray:
        """J_true^T F_ext (N m) for a force F_ext (N, task axes) at the tool point; on a pose
        task F_ext (6,) is a force (N) at the tool point and a torque (N m) about it."""
        J = self.chain.jacobian(self.model, self.data)
        if len(F_ext) == J.shape[0] + 3:
            J = np.vstack([J, self.chain.rotational_jacobian(self.model, self.data)])
        return J.T @ F_ext

    def tool_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The tool's orientation R (3, 3) and world angular velocity J_r qd (3,)."""
        d, ch = self.data, self.chain
        return ch.tool_rotation(d), ch.rotational_jacobian(self.model, d) @ d.qvel[ch.dof]

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        d, ch = self.data, self.chain
        d.ctrl[ch.actuator] = tau / ch.gear
        d.qfrc_applied[ch.dof] = tau_ext
        mujoco.mj_step(self.model, d)
        mujoco.mj_forward(self.model, d)  # positions and Jacobians at the new state

    def set_payload(self, payload: Payload3 | None) -> None:
        self.place_payload(self.model, self.data, payload)
        self.payload = payload

    def place_payload(self, model: mujoco.MjModel, data: mujoco.MjData,
                      payload: Payload3 | None, prefix: str = "") -> None:
        """The grasp (or release) edited into ``model``: this plant's own or a batch's, where
        this arm's names carry ``prefix``."""
        estimate.place_payload(model, data, self.chain.tool, payload, prefix=prefix)

    @property
    def dims(self) -> tuple[int, int]:
        return self.chain.n, self.chain.m

    @property
    def integrator(self) -> int:
        return int(self.model.opt.integrator)

    def batchable(self) -> str | None:
        """Why this run cannot share a batch model (None: it can)."""
        from afsmc.sim.members import batchable

        return batchable(self.model)

    def batch_signature(self) -> tuple:
        """Runs whose plants share this can be members of one batch model."""
        m, ch = self.model, self.chain
        return (self.family, ch.tool, ch.joints, tuple(m.opt.gravity), float(m.opt.timestep),
                int(m.opt.integrator), int(m.nbody))

    @staticmethod
    def side_by_side(plants: Sequence[MjcfPlant]) -> mujoco.MjModel:
        """The plants' arms (each its payload held from t = 0) in one model."""
        return side_by_side([p.spec for p in plants])

    def run_info(self, engine: str) -> dict[str, object]:
        """What a run's ``info`` says of this plant: the arm, its joints and task axes."""
        ch, p = self.chain, self.payload0
        return {"engine": "arm", "arm_engine": engine, "arm": self.name, "joints": ch.joints,
                "task_axes": ch.axes, "grasp_frame": ch.tool,
                "payload0": None if p is None else {"mass": p.mass, "offset": list(p.offset)}}


class AnalyticPlant:
    """The arm as eq. (1) with the true parameters (and ``effects``: rods, armature, viscous
    damping), integrated by classical RK4 at ``timestep``. Friction loss is refused."""

    def __init__(
        self, true_params: ArmParams, *, timestep: float, payload: Payload | None = None,
        effects: PlantEffects | None = None,
    ) -> None:
        if effects is not None and effects.has_friction:
            raise ValueError("joint_friction: the analytic plant cannot model friction loss "
                             "(a constraint force in MuJoCo)")
        self.true_params = true_params
        self.timestep = float(timestep)
        self.payload = self.payload0 = payload
        self.effects = effects
        self.q = np.zeros(2)
        self.qd = np.zeros(2)

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.q = np.array(q, dtype=float)
        self.qd = np.array(qd, dtype=float)

    def observe(self) -> Observation:
        p, pl = self.true_params, self.payload
        return Observation(
            self.q.copy(),
            self.qd.copy(),
            kin.tip_position(self.q, p, pl),
            kin.jacobian(self.q, p, pl) @ self.qd,
        )

    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray:
        return kin.jacobian(self.q, self.true_params, self.payload).T @ F_ext

    def acceleration(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd = M(q)^-1 (tau - V qd - G), eq. (1), true parameters (with the effects: rods and
        armature in M, V, G; damping -D qd)."""
        p, pl = self.true_params, self.payload
        if self.effects is None:
            return np.linalg.solve(dyn.mass_matrix(q, p, pl), tau - dyn.bias(q, qd, p, pl))
        return dyn.forward_dynamics(q, qd, tau, p, pl, effects=self.effects)

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        self.q, self.qd = rk4_step(self.acceleration, self.q, self.qd, tau + tau_ext, self.timestep)

    def set_payload(self, payload: Payload | None) -> None:
        self.payload = payload

    @property
    def model_xml(self) -> str:
        """The arm this plant integrates, as the MJCF MuJoCo would simulate (the same true
        parameters, payload at the start and effects), for the log: its scene is drawn from it
        and ``afsmc validate`` checks it against the analytic model."""
        return exact_xml(build_spec(self.true_params, payload=self.payload0,
                                    timestep=self.timestep, effects=self.effects))

    def run_info(self, engine: str) -> dict[str, object]:
        return dict(TWO_LINK_INFO)


def rk4_step(accel, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, h: float):
    """One classical RK4 step of (q, qd)' = (qd, accel(q, qd, tau)) with tau held constant."""
    k1q, k1v = qd, accel(q, qd, tau)
    k2q, k2v = qd + 0.5 * h * k1v, accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, tau)
    k3q, k3v = qd + 0.5 * h * k2v, accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, tau)
    k4q, k4v = qd + h * k3v, accel(q + h * k3q, qd + h * k3v, tau)
    q_next = q + h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
    qd_next = qd + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q_next, qd_next


BACKENDS: dict[str, type[MujocoPlant] | type[AnalyticPlant]] = {
    "mujoco": MujocoPlant, "analytic": AnalyticPlant}


def make_plant(
    backend: str, true_params: ArmParams, *, timestep: float, payload: Payload | None = None,
    effects: PlantEffects | None = None,
) -> MujocoPlant | AnalyticPlant:
    """A plant of the named backend (``mujoco`` or ``analytic``), with the true arm's effects."""
    return BACKENDS[backend](true_params, timestep=timestep, payload=payload, effects=effects)
