import numpy as np
import pytest

from afsmc.control.fuzzy import RuleBase, gaussian, normalized_basis, smf, zmf


def test_z_and_s_functions_follow_eq_49_and_50_piecewise():
    s = np.linspace(-1, 1, 401)
    z = zmf(s)
    for si, zi in zip(s, z, strict=True):
        if si <= -0.5:
            expected = 1.0
        elif si <= 0:
            expected = 1 - 2 * (si + 0.5) ** 2
        elif si <= 0.5:
            expected = 2 * (si - 0.5) ** 2
        else:
            expected = 0.0
        assert zi == pytest.approx(expected, abs=1e-12)
    np.testing.assert_allclose(z + smf(s), 1.0)


def test_z_function_is_continuous_and_monotone():
    s = np.linspace(-0.6, 0.6, 10001)
    z = zmf(s)
    assert np.all(np.diff(z) <= 1e-15)
    assert np.abs(np.diff(z)).max() < 1e-3


def test_normalized_basis_rows_sum_to_one_and_peak_at_the_nearest_centre():
    rb = RuleBase.uniform(2, ("NB", "NS", "ZE", "PS", "PB"), 0.2)
    for s in np.linspace(-0.3, 0.3, 61):
        psi = rb.basis(np.array([s, -s]))
        np.testing.assert_allclose(psi.sum(axis=1), 1.0)
        assert np.argmax(psi[0]) == np.argmin(np.abs(rb.centres[0] - s))


def test_normalized_basis_never_returns_nan_far_outside_the_rule_base():
    c = np.array([[-0.1, 0.0, 0.1]] * 2)
    w = np.full((2, 3), 0.01)
    psi = normalized_basis(np.array([1e3, -1e3]), c, w)
    assert np.all(np.isfinite(psi))
    np.testing.assert_allclose(psi, [[0, 0, 1], [1, 0, 0]])


def test_gaussian_is_one_at_its_centre():
    np.testing.assert_allclose(gaussian(np.array([0.3]), np.array([[0.3]]), np.array([[0.1]])), 1)
