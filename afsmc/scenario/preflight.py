"""The checks that need physics, made before anything runs (``preflight``), and loading a
scenario file with them (``afsmc.scenario.runs.load_checked``): errors name the file and
the field."""

from __future__ import annotations

from typing import Any

import numpy as np

from afsmc.arm import kinematics as kin
from afsmc.arm.params import ArmParams, InvalidParameter, Payload
from afsmc.control import TaskSpaceController
from afsmc.errors import UserError
from afsmc.scenario.objects import (
    make_controller,
    make_trajectory,
    payload_events,
    payload_of,
    true_params,
)
from afsmc.scenario.schema import Scenario
from afsmc.sim.trajectories import (
    PathError,
    Trajectory,
    check_path,
)

__all__ = ["initial_state", "preflight"]


def initial_state(
    scn: Scenario, trajectory: Trajectory, arm: ArmParams, payload: Payload | None
) -> tuple[np.ndarray, np.ndarray]:
    ini = scn.initial
    if ini.q is not None:
        q0 = np.asarray(ini.q, dtype=float)
    else:
        x0, _, _ = trajectory.at(0.0)
        try:
            q0 = kin.inverse_kinematics(
                x0 + np.asarray(ini.tip_offset), arm, payload, elbow=ini.elbow
            )
        except kin.Unreachable as exc:
            raise UserError(f"initial.tip_offset: {exc}") from None
    return q0, np.asarray(ini.qd, dtype=float)


def preflight(scn: Scenario) -> tuple[Trajectory, TaskSpaceController, np.ndarray, np.ndarray]:
    """The checks that need physics, before anything runs: the path is reachable and clear of
    the singularity for every payload held, the gains make a controller, the start is
    reachable. Raises ``UserError`` naming the field."""
    try:
        arm = true_params(scn)
    except InvalidParameter as exc:
        raise UserError(f"plant.{exc}") from None
    payload0 = payload_of(scn.plant.payload)
    trajectory = make_trajectory(scn)
    held: tuple[Any, ...] = (payload0, *(ev.payload for ev in payload_events(scn)))
    try:
        check_path(trajectory, arm, duration=scn.duration,
                   min_sin_q2=scn.trajectory.singularity_margin, payloads=held)
    except PathError as exc:
        raise UserError(f"trajectory: {exc}") from None
    controller = make_controller(scn)
    q0, qd0 = initial_state(scn, trajectory, arm, payload0)
    return trajectory, controller, q0, qd0
