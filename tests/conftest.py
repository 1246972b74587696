"""Shared fixtures: seeded random states away from the elbow singularity."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.arm.params import TABLE1_NOMINAL, TABLE1_TRUE, ArmParams, Payload

OTHER_ARMS = [
    TABLE1_NOMINAL,
    ArmParams(L1=0.5, L2=1.3, m1=0.7, m2=12.0, g=9.81),
    ArmParams(L1=2.0, L2=0.3, m1=20.0, m2=0.2, g=1.62),
]


def random_states(n: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """n seeded (q, qd) pairs with |sin q2| >= 0.1."""
    rng = np.random.default_rng(seed)
    states = []
    while len(states) < n:
        q = rng.uniform(-np.pi, np.pi, 2)
        if abs(np.sin(q[1])) < 0.1:
            continue
        states.append((q, rng.uniform(-3.0, 3.0, 2)))
    return states


@pytest.fixture
def states() -> list[tuple[np.ndarray, np.ndarray]]:
    return random_states(120)


@pytest.fixture(params=[TABLE1_TRUE, *OTHER_ARMS], ids=["table1", "nominal", "long2", "short2"])
def arm(request: pytest.FixtureRequest) -> ArmParams:
    return request.param


@pytest.fixture(
    params=[None, Payload(2.0, (0.15, 0.0)), Payload(1.0, (0.05, -0.1))],
    ids=["bare", "payload_along", "payload_offset"],
)
def payload(request: pytest.FixtureRequest) -> Payload | None:
    return request.param
