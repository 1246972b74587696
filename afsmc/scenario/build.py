"""A scenario as a ``Setup`` of plain values for ``simulate.simulate``, and the one call that
runs it.

``build`` turns a ``Scenario`` (afsmc.scenario.schema), once ``preflight`` has checked it, into a
``Setup``: a plant, a controller, a trajectory, the disturbance and noise arrays, the payload
events. ``run`` is ``build`` then ``simulate``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afsmc.control import TaskSpaceController
from afsmc.errors import UserError
from afsmc.scenario.objects import (
    make_disturbances,
    payload_events,
    payload_of,
    plant_effects,
    true_params,
)
from afsmc.scenario.preflight import preflight
from afsmc.scenario.schema import Scenario
from afsmc.sim.disturbances import (
    SensorNoise,
    total_disturbance,
)
from afsmc.sim.plant import make_plant
from afsmc.sim.result import RunResult
from afsmc.sim.simulate import PayloadEvent, simulate
from afsmc.sim.trajectories import (
    Trajectory,
)

__all__ = ["Setup", "annotate", "build", "run"]


@dataclass
class Setup:
    """Everything ``simulate.simulate`` needs, as plain values."""

    plant: Any
    controller: TaskSpaceController
    trajectory: Trajectory
    duration: float
    dt: float
    q0: np.ndarray
    qd0: np.ndarray
    T_dX: np.ndarray
    sensor_noise: np.ndarray | None
    substeps: int
    torque_limit: np.ndarray | None
    feedback: str
    events: tuple[PayloadEvent, ...]
    max_error: float
    name: str
    info: dict[str, Any] = field(default_factory=dict)
    control_delay: int = 0
    quantization: tuple[float, float] = (0.0, 0.0)

    def simulate_kwargs(self) -> dict[str, Any]:
        return {
            k: getattr(self, k)
            for k in (
                "plant",
                "controller",
                "trajectory",
                "duration",
                "dt",
                "q0",
                "qd0",
                "T_dX",
                "sensor_noise",
                "substeps",
                "torque_limit",
                "feedback",
                "events",
                "max_error",
                "name",
                "control_delay",
                "quantization",
            )
        }


def build(scn: Scenario) -> Setup:
    """Plain objects for ``simulate``; refuses an unreachable or near-singular path."""
    trajectory, controller, q0, qd0 = preflight(scn)
    arm = true_params(scn)
    payload0 = payload_of(scn.plant.payload)
    events = payload_events(scn)
    effects = plant_effects(scn)
    if effects is not None and effects.has_friction and scn.plant.backend == "analytic":
        raise UserError("plant.joint_friction: the analytic backend cannot model friction loss "
                        "(a constraint force in MuJoCo); use backend mujoco")
    plant = make_plant(scn.plant.backend, arm, timestep=scn.dt / scn.plant.substeps,
                       payload=payload0, effects=effects)
    n = round(scn.duration / scn.dt) + 1
    ts = np.arange(n) * scn.dt
    rng = np.random.default_rng(scn.seed)
    T_dX = total_disturbance(make_disturbances(scn), ts, rng)
    noise = SensorNoise(**scn.noise.model_dump(exclude={"quantization"}))
    sensor_noise = noise.draw(n, rng) if noise.active else None
    limit = None if scn.plant.torque_limit is None else np.asarray(scn.plant.torque_limit)
    return Setup(
        plant=plant,
        controller=controller,
        trajectory=trajectory,
        duration=scn.duration,
        dt=scn.dt,
        q0=q0,
        qd0=qd0,
        T_dX=T_dX,
        sensor_noise=sensor_noise,
        substeps=scn.plant.substeps,
        torque_limit=limit,
        feedback=scn.controller.feedback,
        events=events,
        max_error=scn.max_error,
        name=scn.name,
        control_delay=scn.plant.control_delay,
        quantization=(scn.noise.quantization.joint_position,
                      scn.noise.quantization.tip_position),
        info={
            "seed": scn.seed,
            "backend": scn.plant.backend,
            "arm": arm.as_dict(),
            "payload0": None if payload0 is None
            else {"mass": payload0.mass, "offset": list(payload0.offset)},
        },
    )


def run(scn: Scenario, *, progress=None, backend: str | None = None) -> RunResult:
    """Build and simulate a scenario (optionally on another plant backend)."""
    if backend is not None and backend != scn.plant.backend:
        scn = scn.model_copy(update={"plant": scn.plant.model_copy(update={"backend": backend})})
    setup = build(scn)
    return annotate(simulate(**setup.simulate_kwargs(), progress=progress), setup)


def annotate(result: RunResult, setup: Setup) -> RunResult:
    """Add what the log records about the setup to ``result.info`` (also for batched runs)."""
    result.info.update(setup.info)
    result.info["adaptive_parameters"] = setup.controller.adaptive_parameters
    result.info["fuzzy_rules"] = setup.controller.fuzzy_rules
    if getattr(setup.plant, "model_xml", None):
        result.info["model_xml"] = setup.plant.model_xml
    return result
