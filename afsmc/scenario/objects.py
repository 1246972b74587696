"""From a validated scenario to the plain objects the lower layers take: the true and nominal
arms, the plant effects, payloads and payload events, the law, the path and the disturbances.

Nothing below this layer sees the scenario object.
"""

from __future__ import annotations

from afsmc.arm.params import ArmParams, Payload, PlantEffects
from afsmc.control import TaskSpaceController
from afsmc.errors import UserError
from afsmc.scenario.schema import Scenario, law_of
from afsmc.sim.disturbances import (
    Constant,
    Disturbance,
    Sine,
    Step,
    WhiteNoise,
)
from afsmc.sim.simulate import PayloadEvent
from afsmc.sim.trajectories import (
    Circle,
    FigureEight,
    Hold,
    MinimumJerk,
    Trajectory,
)

__all__ = ["make_controller", "make_disturbances", "make_trajectory", "nominal_params",
           "payload_events", "payload_of", "plant_effects", "true_params"]


def true_params(scn: Scenario) -> ArmParams:
    p = scn.plant
    return ArmParams(L1=p.L1, L2=p.L2, m1=p.m1, m2=p.m2, g=p.g)


def plant_effects(scn: Scenario) -> PlantEffects | None:
    """The true arm's effects beyond eq. (1), or None when it has none (the paper's arm)."""
    p = scn.plant
    effects = PlantEffects(joint_damping=_pair(p.joint_damping),
                           joint_friction=_pair(p.joint_friction),
                           armature=_pair(p.armature), links=p.links)
    return None if effects == PlantEffects() else effects


def nominal_params(scn: Scenario) -> ArmParams:
    p = scn.nominal
    return ArmParams(L1=p.L1, L2=p.L2, m1=p.m1, m2=p.m2, g=p.g)


def payload_of(spec) -> Payload | None:
    return None if spec is None else Payload(spec.mass, tuple(spec.offset))


def payload_events(scn: Scenario) -> tuple[PayloadEvent, ...]:
    return tuple(
        PayloadEvent(ev.t, None if ev.release else payload_of(ev.grasp), ev.update_nominal)
        for ev in scn.plant.events
    )


def make_controller(scn: Scenario) -> TaskSpaceController:
    """The law that ``controller.type`` names, built from its validated ``Spec`` with the
    nominal model of the scenario."""
    law = law_of(scn)
    try:
        return law.from_spec(scn.controller, nominal=nominal_params(scn), dt=scn.dt,
                             nominal_payload=payload_of(scn.nominal.payload))
    except ValueError as exc:
        raise UserError(f"controller.{exc}") from None


def _pair(values) -> tuple[float, float]:
    """A validated two-item list of the schema as the (x, y) tuple the math layer takes."""
    a, b = values
    return float(a), float(b)


def make_trajectory(scn: Scenario) -> Trajectory:
    t = scn.trajectory
    if t.type == "circle":
        return Circle(_pair(t.centre), t.radius, t.period, t.phase)
    if t.type == "figure_eight":
        return FigureEight(_pair(t.centre), _pair(t.amplitude), t.period)
    if t.type == "minimum_jerk":
        return MinimumJerk(_pair(t.start), _pair(t.goal), t.move_time, t.t0)
    return Hold(_pair(t.point))


def make_disturbances(scn: Scenario) -> list[Disturbance]:
    out: list[Disturbance] = []
    for d in scn.disturbance:
        if d.type == "sine":
            out.append(Sine(_pair(d.amplitude), d.omega, d.phase))
        elif d.type == "step":
            out.append(Step(_pair(d.value), d.t0))
        elif d.type == "constant":
            out.append(Constant(_pair(d.value)))
        else:
            out.append(WhiteNoise(_pair(d.sigma)))
    return out
