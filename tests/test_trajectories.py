import numpy as np
import pytest

from afsmc.arm.params import TABLE1_TRUE, Payload
from afsmc.sim.paths import HoldPoint as Hold
from afsmc.sim.trajectories import Circle, FigureEight, MinimumJerk, PathError, check_path

PATHS = [
    Circle((1.0, 0.5), 0.3, 6.0, 0.4),
    FigureEight((1.0, 0.4), (0.3, 0.15), 8.0),
    MinimumJerk((1.2, 0.3), (0.8, 0.8), 2.0, 0.5),
    Hold((1.1, 0.2)),
]


@pytest.mark.parametrize("path", PATHS, ids=lambda p: type(p).__name__)
def test_derivatives_match_finite_differences(path):
    t = np.linspace(0.01, 3.9, 300)
    h = 1e-6
    _x, xd, xdd = path.sample(t)
    xp, xdp, _ = path.sample(t + h)
    xm, xdm, _ = path.sample(t - h)
    np.testing.assert_allclose((xp - xm) / (2 * h), xd, atol=1e-6)
    np.testing.assert_allclose((xdp - xdm) / (2 * h), xdd, atol=1e-5)


def test_minimum_jerk_starts_and_ends_at_rest():
    path = MinimumJerk((1.2, 0.3), (0.8, 0.8), 2.0, 0.5)
    x, xd, _xdd = path.sample(np.array([0.0, 0.5, 2.5, 3.0]))
    np.testing.assert_allclose(x[[0, 1]], [[1.2, 0.3]] * 2)
    np.testing.assert_allclose(x[[2, 3]], [[0.8, 0.8]] * 2)
    np.testing.assert_allclose(xd, 0, atol=1e-12)


def test_a_path_out_of_reach_is_refused():
    with pytest.raises(PathError, match="leaves the workspace"):
        check_path(Circle((1.5, 0.0), 0.5, 5.0), TABLE1_TRUE, duration=5, min_sin_q2=0.1)


def test_a_path_through_the_elbow_singularity_is_refused():
    # |X| = L1 + L2 - 0.005 is nearly stretched out: sin q2 ~ 0.15
    with pytest.raises(PathError, match="singularity"):
        check_path(Hold((1.795, 0.0)), TABLE1_TRUE, duration=1, min_sin_q2=0.2)


def test_a_path_reachable_bare_can_be_refused_with_a_long_tool():
    path = Circle((0.3, 0.0), 0.05, 5.0)
    check_path(path, TABLE1_TRUE, duration=5, min_sin_q2=0.1)
    with pytest.raises(PathError):
        check_path(
            path,
            TABLE1_TRUE,
            duration=5,
            min_sin_q2=0.1,
            payloads=(None, Payload(0.0, (-0.3, 0.0))),
        )
