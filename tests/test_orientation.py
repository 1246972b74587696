"""The orientation maps and the pose task's orientation error, against closed forms and finite
differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afsmc.arm import orientation as ori

RNG = np.random.default_rng(29)


def _random_vectors(count: int, largest: float) -> list[np.ndarray]:
    out = []
    for _ in range(count):
        axis = RNG.standard_normal(3)
        out.append(axis / np.linalg.norm(axis) * RNG.uniform(0.0, largest))
    return out


def _rz(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("w", [*_random_vectors(20, 3.1), np.zeros(3), np.array([1e-10, 0, 0]),
                               np.array([0.0, 0.0, math.pi - 1e-9]),
                               np.array([0.0, math.pi - 1e-3, 0.0])])
def test_log_inverts_exp_and_exp_is_a_rotation(w):
    R = ori.exp_map(w)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(ori.log_map(R), w, atol=1e-9)


def test_a_turn_about_z_has_the_closed_form_error_and_its_inverse_the_opposite_one():
    for theta in (0.3, 1.5, 3.0):
        np.testing.assert_allclose(ori.orientation_error(_rz(theta), np.eye(3)),
                                   [0.0, 0.0, theta], atol=1e-13)
        np.testing.assert_allclose(ori.orientation_error(np.eye(3), _rz(theta)),
                                   [0.0, 0.0, -theta], atol=1e-13)


def test_the_error_rate_is_the_derivative_of_the_error():
    h = 1e-6
    for _ in range(20):
        R = ori.exp_map(_random_vectors(1, 3.0)[0])
        R_d = ori.exp_map(_random_vectors(1, 3.0)[0]) @ R  # up to 3 rad apart
        w, w_d = RNG.standard_normal(3), RNG.standard_normal(3)
        ahead = ori.orientation_error(ori.exp_map(w * h) @ R, ori.exp_map(w_d * h) @ R_d)
        back = ori.orientation_error(ori.exp_map(-w * h) @ R, ori.exp_map(-w_d * h) @ R_d)
        np.testing.assert_allclose(ori.error_rate(R, R_d, w, w_d), (ahead - back) / (2 * h),
                                   atol=2e-6)


def test_at_zero_error_the_rate_is_the_difference_of_the_angular_velocities():
    R = ori.exp_map(np.array([0.2, -0.4, 0.9]))
    w, w_d = np.array([0.1, 0.2, 0.3]), np.array([-0.3, 0.0, 0.5])
    np.testing.assert_allclose(ori.error_rate(R, R, w, w_d), w - w_d, atol=1e-14)


def test_the_cross_product_and_quaternion_errors_part_from_the_rotation_vector():
    """What the module docstring says of robosuite's error and the quaternion error: sin(theta)
    and sin(theta / 2) times the axis, where the rotation vector is theta times it."""
    for theta in (0.1, 1.0, 2.5):
        R, R_d = _rz(theta), np.eye(3)
        cross = 0.5 * sum(np.cross(R[:, i], R_d[:, i]) for i in range(3))
        assert np.linalg.norm(cross) == pytest.approx(math.sin(theta), abs=1e-14)
        q = ori.quat_of_matrix(R @ R_d.T)
        assert np.linalg.norm(q[1:]) == pytest.approx(math.sin(theta / 2), abs=1e-14)
        assert np.linalg.norm(ori.orientation_error(R, R_d)) == pytest.approx(theta, abs=1e-13)


def test_a_quaternion_and_its_matrix_are_one_rotation():
    for w in _random_vectors(10, 3.1):
        R = ori.exp_map(w)
        q = ori.quat_of_matrix(R)
        assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(ori.matrix_of_quat(q), R, atol=1e-13)
        np.testing.assert_allclose(ori.matrix_of_quat(-q), R, atol=1e-13)  # the double cover


def test_roll_pitch_yaw_turn_about_the_fixed_axes_in_order():
    np.testing.assert_allclose(ori.matrix_of_rpy(0, 0, 90), _rz(math.pi / 2), atol=1e-15)
    tool_down = ori.matrix_of_rpy(180, 0, 0)  # the tool's z axis along -z
    np.testing.assert_allclose(tool_down[:, 2], [0.0, 0.0, -1.0], atol=1e-15)
    R = ori.matrix_of_rpy(10, 20, 30)
    expected = _rz(math.radians(30)) @ ori.exp_map([0, math.radians(20), 0]) @ ori.exp_map(
        [math.radians(10), 0, 0])
    np.testing.assert_allclose(R, expected, atol=1e-15)


def test_slerp_runs_the_shortest_arc_at_a_constant_rate():
    R0, R1 = ori.matrix_of_rpy(180, 0, 0), ori.matrix_of_rpy(180, 0, 90)
    np.testing.assert_allclose(ori.slerp(R0, R1, 0.0), R0, atol=1e-15)
    np.testing.assert_allclose(ori.slerp(R0, R1, 1.0), R1, atol=1e-14)
    total = np.linalg.norm(ori.log_map(R1 @ R0.T))
    for u in (0.25, 0.5, 0.8):
        part = np.linalg.norm(ori.log_map(ori.slerp(R0, R1, u) @ R0.T))
        assert part == pytest.approx(u * total, abs=1e-13)


def test_the_vectorised_maps_are_the_maps_row_by_row():
    W = np.array([*_random_vectors(30, 3.1), np.zeros(3), [0.0, 0.0, math.pi - 1e-9],
                  [1e-10, 0.0, 0.0]])
    R = ori.exp_maps(W)
    for w, Rk in zip(W, R, strict=True):
        np.testing.assert_allclose(Rk, ori.exp_map(w), atol=1e-15)
    np.testing.assert_allclose(ori.log_maps(R), [ori.log_map(Rk) for Rk in R], atol=1e-12)
