import numpy as np
import pytest

from afsmc.control.fuzzy import (
    TERMS_5,
    TERMS_7,
    RuleBase,
    gaussian,
    normalized_basis,
    smf,
    zmf,
)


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


@pytest.mark.parametrize("a", [0.5, 0.07, 2.0])
def test_the_z_function_of_any_half_width_is_one_below_minus_a_and_zero_above_a(a):
    s = np.linspace(-1.5 * a, 1.5 * a, 301)
    u = s / (2 * a) + 0.5
    expected = np.where(s <= -a, 1.0, np.where(s >= a, 0.0, np.where(
        u <= 0.5, 1 - 2 * u**2, 2 * (u - 1) ** 2)))
    np.testing.assert_allclose(zmf(s, a), expected, atol=1e-14)
    np.testing.assert_allclose(smf(s, a), 1 - expected, atol=1e-14)
    assert zmf(np.array([0.0]), a)[0] == pytest.approx(0.5)
    assert zmf(np.array([-a / 2]), a)[0] == pytest.approx(1 - 2 * 0.25**2)


def test_the_gaussian_is_eq_57_for_every_rule_and_axis():
    rng = np.random.default_rng(0)
    x = rng.normal(0, 0.2, 2)
    c = rng.normal(0, 0.2, (2, 4))
    w = rng.uniform(0.05, 0.3, (2, 4))
    np.testing.assert_allclose(gaussian(x, c, w), np.exp(-(((x[:, None] - c) / w) ** 2)),
                               rtol=1e-14)


def test_the_normalized_basis_is_eq_60_even_where_the_memberships_are_small():
    rng = np.random.default_rng(1)
    c = np.array([[-0.1, 0.0, 0.1]] * 2)
    w = np.full((2, 3), 0.05)
    for s in (rng.normal(0, 0.1, 2), np.array([0.25, -0.3])):  # sum of mu well below 1
        mu = np.exp(-(((s[:, None] - c) / w) ** 2))
        np.testing.assert_allclose(normalized_basis(s, c, w), mu / mu.sum(axis=1, keepdims=True),
                                   rtol=1e-12)


def test_only_the_axis_whose_memberships_underflow_takes_the_nearest_rule():
    c = np.array([[-0.1, 0.0, 0.1], [-0.1, 0.0, 0.1]])
    w = np.full((2, 3), 0.01)
    s = np.array([0.03, -1e3])  # axis x: ordinary; axis y: every Gaussian underflows
    mu_x = np.exp(-(((0.03 - c[0]) / 0.01) ** 2))
    psi = normalized_basis(s, c, w)
    np.testing.assert_allclose(psi[0], mu_x / mu_x.sum(), rtol=1e-12)
    np.testing.assert_array_equal(psi[1], [1.0, 0.0, 0.0])
    psi = normalized_basis(np.array([1e3, 0.0]), c, w)
    np.testing.assert_array_equal(psi[0], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(psi[1], normalized_basis(np.array([0.0, 0.0]), c, w)[1])


def test_a_uniform_rule_base_spaces_centres_evenly_with_the_spacing_as_width():
    rb = RuleBase.uniform(2, ("NB", "NS", "ZE", "PS", "PB"), 0.2)
    np.testing.assert_allclose(rb.centres, [[-0.2, -0.1, 0.0, 0.1, 0.2]] * 2, atol=1e-15)
    np.testing.assert_allclose(rb.widths, np.full((2, 5), 0.1))
    assert rb.size == 5 and rb.terms == ("NB", "NS", "ZE", "PS", "PB")
    three = RuleBase.uniform(3, ("N", "Z", "P"), 1.0)
    assert three.centres.shape == (3, 3)
    np.testing.assert_allclose(three.widths, 1.0)


def test_a_rule_base_from_lists_shares_or_splits_axes_and_names_its_terms():
    rb = RuleBase.of([-1.0, 0.0, 2.0], 0.5)
    np.testing.assert_array_equal(rb.centres, [[-1.0, 0.0, 2.0]] * 2)
    np.testing.assert_array_equal(rb.widths, np.full((2, 3), 0.5))
    assert rb.terms == ("R0", "R1", "R2")
    per_axis = RuleBase.of([[-1.0, 1.0], [-2.0, 2.0]], [[0.3, 0.4], [0.5, 0.6]])
    np.testing.assert_array_equal(per_axis.widths, [[0.3, 0.4], [0.5, 0.6]])
    np.testing.assert_array_equal(per_axis.centres[1], [-2.0, 2.0])
    assert RuleBase.of(np.arange(7.0), 1.0).terms == TERMS_7
    assert RuleBase.of(np.arange(5.0), 1.0).terms == TERMS_5
    assert RuleBase.of([0.0, 1.0], 1.0, ("A", "B")).terms == ("A", "B")
    with pytest.raises(ValueError, match=r"^centres and widths must have the same number of rules"):
        RuleBase.of([0.0, 1.0, 2.0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"^widths must be > 0$"):
        RuleBase.of([0.0, 1.0], [1.0, 0.0])
    np.testing.assert_allclose(rb.basis(np.array([0.0, 2.0])),
                               normalized_basis(np.array([0.0, 2.0]), rb.centres, rb.widths))
