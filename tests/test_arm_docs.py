"""What the README's arm section shows works as shown: the spatial arm's figure is drawn from a
log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from afsmc import log as mcaplog
from afsmc.cli import main
from afsmc.errors import UserError
from afsmc.scenario.shipped import scenario_path
from afsmc.view.arm_figure import arm_figure, chain_points


def _short_log(tmp_path, relative: str, duration: float, **plant) -> Path:
    raw = yaml.safe_load(scenario_path(relative).read_text())
    raw["duration"] = duration
    raw["plant"].update(plant)
    path, out = tmp_path / "arm.yaml", tmp_path / "arm.mcap"
    path.write_text(yaml.safe_dump(raw))
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def ur5e_log(tmp_path_factory):
    events = [{"t": 0.1, "grasp": {"mass": 1.5, "offset": [0.0, 0.0, 0.05]}},
              {"t": 0.2, "release": True}]
    return _short_log(tmp_path_factory.mktemp("fig"), "arms/ur5e_grasp.yaml", 0.3,
                      events=events)


def test_the_figure_draws_the_arm_where_the_log_says_its_tool_was(ur5e_log):
    data = mcaplog.read(ur5e_log)
    r = data.result
    rows = [0, r.steps // 2, r.steps - 1]
    points = chain_points(data.model_xml, tuple(r.info["joints"]), "tool", r.q[rows])
    assert points.shape == (3, 8, 3)  # world, six bodies, the tool; per pose
    np.testing.assert_allclose(points[:, -1], r.x[rows], atol=1e-12)
    assert np.abs(points[0] - points[-1]).max() > 1e-4  # each pose its own, not the last one


def test_the_figure_of_a_spatial_arm_is_a_small_png(ur5e_log, tmp_path):
    out = arm_figure(ur5e_log, tmp_path / "arm.png")
    with Image.open(out) as png:
        assert png.format == "PNG" and png.size[0] > png.size[1] > 300
    assert out.stat().st_size < 200_000


def test_the_figure_refuses_a_planar_arms_log(tmp_path):
    log = _short_log(tmp_path, "arms/three_link_circle.yaml", 0.05)
    with pytest.raises(UserError, match="not a spatial arm"):
        arm_figure(log, tmp_path / "arm.png")
