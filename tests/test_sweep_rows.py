"""A sweep member's row accumulated chunk by chunk (no series kept) is the row of its whole
series (``metrics.summary``), to the last bit, for runs that end ok and runs that fail."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afsmc import metrics
from afsmc.scenario.files import load_scenario
from afsmc.scenario.runs import prepare
from afsmc.scenario.shipped import scenario_path
from afsmc.sim.batch import batch_rows, simulate_batch
from afsmc.sim.batch_metrics import PairwiseSum
from afsmc.sim.outcome import CHUNK


@pytest.mark.parametrize("length", [1, 7, 8, 127, 128, 129, 1000, 4097, 30001])
def test_the_pairwise_sum_fed_in_blocks_is_numpys_sum_of_the_whole_series(length):
    rng = np.random.default_rng(length)
    x = rng.random((length, 3)) ** 4
    acc = PairwiseSum(length, 3)
    i = 0
    while i < length:
        step = int(rng.integers(1, 700))
        acc.add(x[i:i + step])
        i += step
    for c in range(3):
        assert acc.total()[c] == np.add.reduce(x[:, c].copy())
        assert math.sqrt(acc.total()[c] / length) == float(np.sqrt(np.mean(x[:, c] ** 1)))


def _same(row: dict[str, float], want: dict[str, float]) -> list[str]:
    return [k for k, v in row.items()
            if not (v == want[k] or (math.isnan(v) and math.isnan(want[k])))]


def _runs(path: str, duration: float, max_errors: list[float]) -> list[dict]:
    runs = []
    for i, e in enumerate(max_errors):
        scn = load_scenario(scenario_path(path), [("duration", duration), ("max_error", e),
                                                  ("nominal.m1" if "paper" in path else
                                                   "nominal.mass_scale", 1.0 + 0.05 * i)])
        runs.append(prepare(scn).kwargs)
    return runs


@pytest.mark.parametrize(("path", "duration", "max_errors"), [
    # longer than a compiled chunk; one member ends ok, the others leave the path at
    # different steps (each its own window after the transient)
    ("paper/step3_2_afsmc80.yaml", 1.1 * CHUNK * 0.0005, [0.5, 2e-5, 4e-5, 6e-5]),
    ("arms/three_link_circle.yaml", 0.3, [0.5, 1e-4]),
    ("arms/puma_pose.yaml", 0.2, [0.5, 1e-4]),  # m = 6: the tool point's errors apart
    ("arms/ur5e_pointing.yaml", 0.2, [0.5, 1e-4]),  # m = 5: a pointed axis
])
def test_a_batchs_rows_without_series_are_its_full_series_rows_to_the_bit(path, duration,
                                                                         max_errors):
    streamed = batch_rows(_runs(path, duration, max_errors))
    full = simulate_batch(_runs(path, duration, max_errors), full=False)
    statuses = []
    for (res, row), ref in zip(streamed, full, strict=True):
        assert (res.status, res.steps) == (ref.status, ref.steps)
        statuses.append(res.status)
        want = metrics.summary(ref.t, ref.e, ref.tau, ref.dt) if ref.steps else {}
        assert set(row) <= set(want)
        assert {k for k in want if k.startswith(("max_abs_e_", "chattering_"))
                and not k.endswith("_all")} <= set(row)
        assert _same(row, want) == []
    assert statuses[0] == "ok" and "failed" in statuses
