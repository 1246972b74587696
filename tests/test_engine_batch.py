"""A run inside a batch gives the same result as the same run alone: B arms in one MuJoCo
model, each with its own truths, payload events, nominal model, gains, start, disturbance and
noise; a failing member stops alone; a sweep's rows are those of its samples run alone."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc import metrics
from afsmc.scenario.build import build
from afsmc.sim.batch import batch_key, simulate_batch
from afsmc.sim.simulate import simulate
from afsmc.sweep.execute import run_sample, run_sweep
from afsmc.sweep.file import expand, load_sweep

from .helpers import shipped

MEMBERS = [
    ("paper/step1_smc.yaml", {"plant.m2": 4.4, "initial.tip_offset": [0.01, -0.02]}),
    ("paper/step3_2_afsmc80.yaml", {"nominal.m1": 5.5, "plant.payload": {
        "mass": 0.7, "offset": [0.05, 0.0]}}),
    ("paper/step2_fsmc.yaml", {"max_error": 0.0284}),  # leaves the path at step 2
    ("payload_grasp.yaml", {"plant.events": [
        {"t": 0.1, "grasp": {"mass": 2.0, "offset": [0.1, 0.05]}, "update_nominal": True},
        {"t": 0.3, "release": True}]}),
    ("paper/step3_3_shahnazi.yaml", {"plant.L1": 1.05, "noise.tip_position": 1e-4,
                                     "seed": 3}),
    ("baselines/super_twisting.yaml", {"disturbance": [{"type": "noise", "sigma": [5, 5]}]}),
    ("baselines/computed_torque.yaml", {"controller.feedback": "nominal_fk"}),
    ("paper/step3_1_afsmc61.yaml", {"plant.torque_limit": [50.0, 20.0]}),  # fails at 0.36 s
]


def _scenarios(duration: float = 0.4):
    return [shipped(path, **{"duration": duration, **sets}) for path, sets in MEMBERS]


def test_every_member_of_a_batch_computes_what_it_computes_alone():
    scns = _scenarios()
    batch = simulate_batch([build(s).simulate_kwargs() for s in scns])
    assert all(r.info["engine"] == "compiled" for r in batch)
    statuses = []
    for scn, got in zip(scns, batch, strict=True):
        alone = simulate(**build(scn).simulate_kwargs())
        reference = simulate(**build(scn).simulate_kwargs(), engine="readable")
        assert (got.status, got.message, got.steps) == (alone.status, alone.message,
                                                        alone.steps) == (
            reference.status, reference.message, reference.steps)
        for key in alone.series:
            assert np.array_equal(got.series[key], alone.series[key]), (scn.name, key)
        for key in alone.terms:
            assert np.array_equal(got.terms[key], alone.terms[key]), (scn.name, key)
        assert np.array_equal(got.state, alone.state)
        assert [e.message for e in got.events] == [e.message for e in alone.events]
        assert np.abs(got.q - reference.q).max(initial=0.0) <= 1e-12
        scale = max(1.0, float(np.abs(reference.tau).max(initial=0.0)))
        assert np.abs(got.tau - reference.tau).max(initial=0.0) <= 1e-12 * scale
        row = metrics.summary(got.t, got.e, got.tau, got.dt)
        assert row == metrics.summary(alone.t, alone.e, alone.tau, alone.dt)
        statuses.append((got.status, got.steps))
    failed = [steps for status, steps in statuses if status == "failed"]
    assert len(failed) == 2 and min(failed) == 2 and max(failed) > 700  # the others went on
    assert all(steps == batch[0].steps for status, steps in statuses if status == "ok")
    assert any(e.kind == "grasp" for r in batch for e in r.events)


def test_a_metrics_only_batch_gives_the_same_metrics_rows():
    scns = _scenarios(0.3)
    full = simulate_batch([build(s).simulate_kwargs() for s in scns])
    light = simulate_batch([build(s).simulate_kwargs() for s in scns], full=False)
    for a, b in zip(full, light, strict=True):
        assert (a.status, a.message, a.steps) == (b.status, b.message, b.steps)
        assert metrics.summary(a.t, a.e, a.tau, a.dt) == metrics.summary(b.t, b.e, b.tau, b.dt)


def test_runs_of_another_length_or_plant_cannot_share_a_batch():
    a, b = (build(shipped("paper/step1_smc.yaml", duration=d)).simulate_kwargs()
            for d in (0.2, 0.3))
    analytic = build(shipped("paper/step1_smc.yaml", duration=0.2,
                             **{"plant.backend": "analytic"})).simulate_kwargs()
    assert batch_key(a) != batch_key(b) and batch_key(analytic) is None
    with pytest.raises(ValueError, match="batch_key"):
        simulate_batch([a, b])


SWEEP = """
name: rows
base: paper/step3_2_afsmc80.yaml
set: {duration: 0.3}
grid:
  controller.type: [smc36, afsmc80, shahnazi, super_twisting]
  max_error: [0.5, 0.0284]
random:
  nominal.m1: {uniform: [4.0, 6.0]}
  plant.payload.mass: {uniform: [0.0, 2.0]}
samples: 2
seed: 4
"""


def _comparable(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def test_a_batched_sweep_gives_the_rows_of_each_sample_run_alone(tmp_path):
    path = tmp_path / "rows.yaml"
    path.write_text(SWEEP)
    samples = list(expand(*load_sweep(path)))
    batched, _ = run_sweep(samples, workers=0, batch=12)
    alone = [run_sample(s) for s in samples]
    assert _comparable(batched) == _comparable(alone)
    assert {r["status"] for r in batched} == {"ok", "failed"}
    # and the readable loop's metrics agree to float noise
    for sample, row in zip(samples, batched, strict=True):
        from afsmc.scenario.files import scenario_from_dict

        scn = scenario_from_dict(sample.scenario, source="t")
        ref = simulate(**build(scn).simulate_kwargs(), engine="readable")
        want = metrics.summary(ref.t, ref.e, ref.tau, ref.dt) if ref.steps else {}
        assert row["status"] == ref.status
        for key in ("max_abs_e_x", "rms_e", "max_abs_tau", "chattering"):
            if key in want:
                assert abs(row[key] - want[key]) <= 1e-9 * max(1.0, abs(want[key])), key
