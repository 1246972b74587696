"""The analytic side of every check: one model, the one the analytic rerun integrates.

``afsmc validate`` and ``afsmc check-model`` compare a log and its MuJoCo model with eq. (1).
Every check takes eq. (1) from an ``AnalyticModel``, and an ``AnalyticModel`` takes it from the
analytic plant (``afsmc.sim.plant.AnalyticPlant``): for a log, the very plant that
``run(scenario, backend="analytic")`` builds from the attached scenario. The forward-dynamics
check, the tau_ext check, the per-step replay and the rerun therefore share one model: extend the
analytic plant (a new plant effect) and every check follows. A check that the model cannot
support (e.g. a per-step replay where the applied torque is not the logged one) says so through
the ``not_applicable`` reasons of ``afsmc.check.validate``, never by a silent ok.
"""

from __future__ import annotations

import numpy as np

from afsmc.arm.params import ArmParams, Payload
from afsmc.sim.plant import AnalyticPlant

__all__ = ["AnalyticModel"]


class AnalyticModel:
    """Eq. (1) of the true arm, queried at any state and payload.

    ``acceleration`` is qdd = M(q)^-1 (u - h(q, qd)) with u = tau + tau_ext (N m), the only
    analytic acceleration the checks use; ``generalized_force`` is tau_ext = J_true(q)^T F_ext
    at the measured point; ``control_step`` is one control period of the plant's own integrator
    under a zero-order hold of tau and tau_ext.
    """

    def __init__(self, plant: AnalyticPlant) -> None:
        self._plant = plant

    @classmethod
    def of_params(cls, params: ArmParams, *, timestep: float) -> AnalyticModel:
        """The analytic plant of ``params`` (gravity included) at physics step ``timestep`` (s)."""
        return cls(AnalyticPlant(params, timestep=timestep))

    @classmethod
    def of_scenario(cls, scn) -> AnalyticModel:
        """The analytic plant exactly as the rerun of ``scn`` (a ``Scenario``) builds it."""
        from afsmc.scenario.build import build

        analytic = scn.model_copy(update={"plant": scn.plant.model_copy(
            update={"backend": "analytic"})})
        plant = build(analytic).plant
        if not isinstance(plant, AnalyticPlant):  # pragma: no cover - make_plant's contract
            raise TypeError(f"the analytic backend built a {type(plant).__name__}")
        return cls(plant)

    @property
    def params(self) -> ArmParams:
        return self._plant.true_params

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
