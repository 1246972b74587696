"""``afsmc sweep`` over an arm from an MJCF: its mis-estimation (global and per-body scales, the
payload, the gains) is sampled like any field, and each row keeps every axis and joint."""

from __future__ import annotations

import csv
import math

import yaml

from afsmc.cli import main
from afsmc.scenario.shipped import scenario_path
from afsmc.sweep.execute import arm_metric_columns, metric_columns
from afsmc.sweep.file import expand, load_sweep


def test_a_larger_mass_error_on_the_puma_gives_a_larger_error_in_a_row_with_all_six_joints(
        tmp_path):
    sweep = tmp_path / "puma.yaml"
    sweep.write_text(yaml.safe_dump({
        "name": "puma", "base": str(scenario_path("arms/puma_circle.yaml")),
        "set": {"duration": 0.2, "nominal.length_scale": 1.0, "nominal.inertia_scale": 0.9,
                "nominal.bodies.link2.mass_scale": 1.2, "plant.payload.mass": 0.5,
                "controller.Gamma": 3.0},
        "grid": {"nominal.mass_scale": [1.0, 0.4]}}))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    with (out / "results.csv").open(encoding="utf-8") as f:
        exact, wrong = list(csv.DictReader(f))
    assert (exact["nominal.mass_scale"], wrong["nominal.mass_scale"]) == ("1.0", "0.4")
    columns = arm_metric_columns(3, 6)
    assert {"max_abs_e_z", "chattering_6", "max_abs_tau_6_late", "max_e"} <= set(columns)
    for row in (exact, wrong):
        assert row["status"] == "ok"
        assert all(math.isfinite(float(row[c])) for c in columns)
    assert float(wrong["rms_e"]) > float(exact["rms_e"])
    assert float(wrong["max_e"]) > float(exact["max_e"])
    assert "max |e_z|" in (out / "summary.md").read_text(encoding="utf-8")


def test_the_shipped_arm_sweep_samples_the_pumas_model_and_a_paper_sweep_keeps_its_columns():
    spec, bases = load_sweep(scenario_path("sweeps/arm_robustness.yaml"))
    samples = list(expand(spec, bases))
    assert 2 <= len(samples) <= 8  # a handful of runs
    assert {"nominal.mass_scale", "nominal.inertia_scale", "nominal.length_scale",
            "plant.payload.mass", "nominal.bodies.link3.mass_scale"} <= set(spec.varied)
    assert len({s.values["nominal.mass_scale"] for s in samples}) == spec.samples
    assert metric_columns(samples)[-len(arm_metric_columns(3, 6)):] == arm_metric_columns(3, 6)
    spec, bases = load_sweep(scenario_path("sweeps/robustness.yaml"))
    paper = list(expand(spec, bases))[:2]
    assert "max_abs_e_z" not in metric_columns(paper) and "max_e" not in metric_columns(paper)


def test_a_sweep_steps_an_arms_samples_as_one_batch_with_the_rows_each_gives_alone(
        tmp_path, monkeypatch):
    from afsmc.sim import batch
    from afsmc.sweep.execute import run_sample, run_samples

    sizes: list[int] = []
    real = batch.batch_rows

    def counted(runs, **kwargs):
        sizes.append(len(runs))
        return real(runs, **kwargs)

    monkeypatch.setattr(batch, "batch_rows", counted)

    sweep = tmp_path / "three.yaml"
    sweep.write_text(yaml.safe_dump({
        "name": "three", "base": str(scenario_path("arms/three_link_circle.yaml")),
        "set": {"duration": 0.2}, "grid": {"nominal.mass_scale": [0.8, 1.0, 1.3]}}))
    spec, bases = load_sweep(sweep)
    samples = list(expand(spec, bases))
    together = run_samples(samples)
    assert sizes == [3]
    columns = metric_columns(samples)
    for sample, row in zip(samples, together, strict=True):
        alone = run_sample(sample)
        assert row["status"] == alone["status"] == "ok"
        assert all(row[c] == alone[c] for c in columns), sample.values
    assert len({row["rms_e"] for row in together}) == 3  # the samples differ
