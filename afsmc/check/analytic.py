"""The analytic side of every check: one model, the one the analytic rerun integrates.

``afsmc validate`` and ``afsmc check-model`` compare a log and its MuJoCo model with eq. (1).
Every check takes eq. (1) from an ``AnalyticModel``, and an ``AnalyticModel`` takes it from the
analytic plant (``afsmc.sim.plant.AnalyticPlant``): for a log, the very plant that
``run(scenario, backend="analytic")`` builds from the attached scenario, with the scenario's plant
effects (``PlantEffects``: rods, armature and viscous damping are in M, h and the passive force).
The forward-dynamics check, the tau_ext check, the per-step replay and the rerun therefore share
one model: extend the analytic plant (a new plant effect) and every check follows.

Friction loss is the one effect the model cannot include (a dry-friction constraint that MuJoCo
solves each step, with no closed form). For a scenario with it the model is the arm without it
and ``not_modelled`` says why: the checks that integrate the motion (replay, rerun) then do not
apply, and the forward-dynamics check takes the friction force from MuJoCo and only bounds it
(``friction_bound``). The analytic side always comes from the scenario, never from the attached
model, so an effect edited into model.xml alone shows up as a residual.
"""

from __future__ import annotations

import numpy as np

from afsmc.arm import dynamics as dyn
from afsmc.arm.params import ArmParams, Payload, PlantEffects
from afsmc.sim.plant import AnalyticPlant

__all__ = ["FRICTION_NOT_MODELLED", "AnalyticModel"]

FRICTION_NOT_MODELLED = ("plant.joint_friction = {friction}: friction loss is a constraint force "
                         "that MuJoCo solves each step; eq. (1) has no closed form for it")


class AnalyticModel:
    """Eq. (1) of the true arm (with its plant effects), queried at any state and payload.

    ``acceleration`` is qdd = M(q)^-1 (u - h(q, qd) - D qd) with u = tau + tau_ext (N m), the
    only analytic acceleration the checks use; ``generalized_force`` is tau_ext = J_true(q)^T
    F_ext at the measured point; ``control_step`` is one control period of the plant's own
    integrator under a zero-order hold of tau and tau_ext. ``mass_matrix`` and ``bias`` are the
    terms MuJoCo's ``mj_fullM`` and ``qfrc_bias`` must equal.
    """

    def __init__(self, plant: AnalyticPlant, *, friction: tuple[float, float] = (0.0, 0.0)
                 ) -> None:
        self._plant = plant
        self._friction = (float(friction[0]), float(friction[1]))

    @classmethod
    def of_params(cls, params: ArmParams, *, timestep: float,
                  effects: PlantEffects | None = None) -> AnalyticModel:
        """The analytic plant of ``params`` (gravity included) at physics step ``timestep`` (s),
        with ``effects`` (friction loss is taken out and kept as ``friction_bound``)."""
        friction = effects.joint_friction if effects is not None else (0.0, 0.0)
        if effects is not None and effects.has_friction:
            effects = PlantEffects(joint_damping=effects.joint_damping,
                                   armature=effects.armature, links=effects.links)
        return cls(AnalyticPlant(params, timestep=timestep, effects=effects),
                   friction=(friction[0], friction[1]))

    @classmethod
    def of_scenario(cls, scn) -> AnalyticModel:
        """The analytic plant exactly as the rerun of ``scn`` (a ``Scenario``) builds it; for a
        scenario with friction loss, the rerun's plant without it."""
        from afsmc.scenario.build import build

        plant_spec = scn.plant.model_copy(update={"backend": "analytic",
                                                  "joint_friction": [0.0, 0.0]})
        plant = build(scn.model_copy(update={"plant": plant_spec})).plant
        if not isinstance(plant, AnalyticPlant):  # pragma: no cover - make_plant's contract
            raise TypeError(f"the analytic backend built a {type(plant).__name__}")
        return cls(plant, friction=tuple(float(f) for f in np.broadcast_to(
            np.asarray(scn.plant.joint_friction, dtype=float), (2,))))

    @property
    def params(self) -> ArmParams:
        return self._plant.true_params

    @property
    def effects(self) -> PlantEffects | None:
        """The effects the model includes (never friction loss)."""
        return self._plant.effects

    @property
    def friction_bound(self) -> np.ndarray:
        """The declared friction loss per joint (N m, (2,)): the largest friction force."""
        return np.array(self._friction)

    @property
    def not_modelled(self) -> str:
        """Why the model cannot reproduce the logged motion ("" when it can)."""
        if any(f > 0 for f in self._friction):
            return FRICTION_NOT_MODELLED.format(
                friction=f"[{self._friction[0]:g}, {self._friction[1]:g}] N m")
        return ""

    def mass_matrix(self, q: np.ndarray, *, payload: Payload | None) -> np.ndarray:
        """M(q) (kg m^2, (2, 2)) with rods and armature."""
        return dyn.mass_matrix(q, self.params, payload, effects=self.effects)

    def bias(self, q: np.ndarray, qd: np.ndarray, *, payload: Payload | None) -> np.ndarray:
        """h(q, qd) = V qd + G (N m, (2,)) with rods; MuJoCo's ``qfrc_bias``."""
        return dyn.bias(q, qd, self.params, payload, effects=self.effects)

    def acceleration(self, q: np.ndarray, qd: np.ndarray, u: np.ndarray, *,
                     payload: Payload | None) -> np.ndarray:
        """qdd (rad/s^2, (2,)) under the total generalized force u = tau + tau_ext (N m, (2,))."""
        self._plant.set_payload(payload)
        return self._plant.acceleration(q, qd, u)

    def generalized_force(self, q: np.ndarray, F_ext: np.ndarray, *,
                          payload: Payload | None) -> np.ndarray:
        """tau_ext = J_true(q)^T F_ext (N m, (2,)) for a force F_ext (N, (2,)) at the tool point
        of ``payload`` (the link-2 tip when None)."""
        self._plant.set_payload(payload)
        self._plant.reset(q, np.zeros(2))
        return self._plant.generalized_force(np.asarray(F_ext, dtype=float))

    def control_step(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray,
                     tau_ext: np.ndarray, *, payload: Payload | None,
                     substeps: int) -> tuple[np.ndarray, np.ndarray]:
        """(q, qd) after ``substeps`` plant steps from (q, qd) with tau, tau_ext held (N m)."""
        plant = self._plant
        plant.set_payload(payload)
        plant.reset(q, qd)
        for _ in range(substeps):
            plant.step(tau, tau_ext)
        obs = plant.observe()
        return obs.q, obs.qd
