"""Desired orientations: each path's angular velocity and acceleration are the derivatives of
its frames, and each does what it is named for."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm import orientation as ori
from afsmc.sim.orientation_paths import FixedOrientation, LookAt, PosePath, Slerp, Turn
from afsmc.sim.paths import Circle3

DOWN = ori.matrix_of_rpy(180, 0, 0)
CIRCLE = Circle3((0.5, 0.0, 0.3), (0.0, 0.0, 1.0), 0.1, 4.0)
PATHS = {
    "fixed": FixedOrientation(DOWN),
    "slerp": Slerp(DOWN, ori.matrix_of_rpy(180, 0, 90), move_time=2.0, t0=0.5),
    "turn": Turn(DOWN, (0.0, 0.0, 1.0), 0.4),
    "look_at": LookAt((0.5, 0.0, 0.0), CIRCLE),
}


@pytest.mark.parametrize("name", list(PATHS))
def test_the_angular_velocity_and_acceleration_are_the_frames_derivatives(name):
    path, h = PATHS[name], 1e-5
    t = np.array([0.3, 1.0, 1.5, 2.2, 3.1])
    R, omega, alpha = path.sample(t)
    Ra, wa, _ = path.sample(t + h)
    Rb, wb, _ = path.sample(t - h)
    for k in range(len(t)):
        np.testing.assert_allclose(ori.log_map(Ra[k] @ Rb[k].T) / (2 * h), omega[k], atol=1e-6)
        np.testing.assert_allclose((wa[k] - wb[k]) / (2 * h), alpha[k], atol=2e-4)
        np.testing.assert_allclose(R[k] @ R[k].T, np.eye(3), atol=1e-12)


def test_a_slerp_starts_and_ends_at_rest_on_its_two_orientations():
    path = PATHS["slerp"]
    R, omega, _ = path.sample(np.array([0.0, 0.5, 2.5, 4.0]))
    np.testing.assert_allclose(R[0], DOWN, atol=1e-15)
    np.testing.assert_allclose(R[-1], ori.matrix_of_rpy(180, 0, 90), atol=1e-12)
    assert not omega[[0, 1, 2, 3]].any()  # held before t0 and after t0 + move_time


def test_a_turn_turns_about_its_axis_at_its_rate():
    R, _, _ = PATHS["turn"].sample(np.array([0.0, 2.5]))
    np.testing.assert_allclose(ori.log_map(R[1] @ R[0].T), [0.0, 0.0, 1.0], atol=1e-13)


def test_look_at_points_the_tool_z_axis_at_the_point_all_along_the_path():
    path = PosePath(CIRCLE, PATHS["look_at"])
    t = np.linspace(0.0, 4.0, 9)
    x, R = path.sample(t)[0], path.frames(t)
    assert x.shape == (9, 6) and not x[:, 3:].any()  # the orientation part: relative to R_d
    for xk, Rk in zip(x[:, :3], R, strict=True):
        sight = np.array([0.5, 0.0, 0.0]) - xk
        np.testing.assert_allclose(Rk[:, 2], sight / np.linalg.norm(sight), atol=1e-12)
