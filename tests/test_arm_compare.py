"""``afsmc compare`` of logs of a spatial arm: every task axis and every joint."""

from __future__ import annotations

import matplotlib.image as mpimg

from afsmc.log.logged_run import run_and_log
from afsmc.scenario.files import read_yaml
from afsmc.scenario.schema import validate_scenario as validate_any
from afsmc.scenario.shipped import scenario_path
from afsmc.view import plots
from afsmc.view.compare import compare_logs, format_comparison


def test_compare_of_puma_logs_has_the_third_axis_and_all_six_joints(tmp_path):
    raw = read_yaml(scenario_path("arms/puma_circle.yaml"))
    raw["duration"] = 0.1
    logs = []
    for law in ("afsmc80", "smc36"):
        out = tmp_path / f"{law}.mcap"
        run_and_log(validate_any({**raw, "controller": {"type": law}}), out)
        logs.append(out)
    pairs = compare_logs(logs)
    table = format_comparison([row for row, _ in pairs])
    header = table.splitlines()[0]
    for column in ("max|e_z|", "rms e_z", "max|tau6|", "C_6", "max|tau3|"):
        assert column in header, column
    assert "max|tau7|" not in header
    results = [d.result for _, d in pairs]
    three = read_yaml(scenario_path("arms/three_link_circle.yaml"))
    three["duration"] = 0.1
    run_and_log(validate_any(three), tmp_path / "three.mcap")
    (_, planar), = compare_logs([tmp_path / "three.mcap"])
    six = mpimg.imread(plots.joint_torques(results, tmp_path / "t6.png", detail=None))
    three_joints = mpimg.imread(plots.joint_torques([planar.result], tmp_path / "t3.png",
                                                    detail=None))
    assert six.shape[1] > 1.5 * three_joints.shape[1]  # a column per joint
    e3 = mpimg.imread(plots.tracking_errors(results, tmp_path / "e3.png"))
    e2 = mpimg.imread(plots.tracking_errors([planar.result], tmp_path / "e2.png"))
    assert e3.shape[1] > e2.shape[1]  # e_z beside e_x, e_y
