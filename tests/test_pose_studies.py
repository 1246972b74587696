"""Sweeps and studies run on a pose or pointing task as on a point task: their rows carry the
orientation's axes, a tuned scalar gain means the tool point's on every axis."""

from __future__ import annotations

import csv
import math

import yaml

from afsmc.cli import main
from afsmc.scenario.shipped import scenario_path


def test_a_sweep_over_a_pointing_task_gives_rows_with_the_turns_errors(tmp_path):
    sweep = tmp_path / "pointing_sweep.yaml"
    sweep.write_text(yaml.safe_dump({
        "name": "pointing_sweep", "base": str(scenario_path("arms/ur5e_pointing.yaml")),
        "set": {"duration": 0.3}, "grid": {"nominal.mass_scale": [0.8, 1.2]}}))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for row in rows:
        for key in ("max_abs_e_z", "max_abs_e_ru", "max_abs_e_rv", "max_e_o"):
            assert math.isfinite(float(row[key])), key
        assert float(row["max_e_o"]) >= max(float(row["max_abs_e_ru"]),
                                            float(row["max_abs_e_rv"]))


def test_tuning_and_the_battery_run_on_a_pose_task(tmp_path):
    out = tmp_path / "study"
    assert main(["study", "tune", "--quick", "--scenario", "arms/ur5e_pointing.yaml",
                 "--laws", "afsmc80", "--workers", "0", "--out", str(out), "--quiet"]) == 0
    costs = [float(t["cost"]) for t in csv.DictReader((out / "tune" / "trials.csv").open())]
    assert len(costs) == 4 and min(costs) < 1e-2  # a scalar gain scaled per axis: tracks
    assert main(["study", "battery", "--quick", "--scenario", "arms/ur5e_pose.yaml",
                 "--laws", "smc36", "--workers", "0", "--out", str(out), "--quiet"]) == 0
    assert (out / "report.md").is_file()
