"""Joint ranges from the MJCF: a path whose inverse kinematics leaves one is refused before
the run, naming the joint and the time."""

from __future__ import annotations

import pytest

from afsmc.arm.mjcf import models_dir
from afsmc.errors import UserError
from afsmc.scenario.build import build
from tests.helpers import shipped


def _three_link_with_range(tmp_path, low: float, high: float) -> str:
    xml = (models_dir() / "three_link.xml").read_text()
    limited = xml.replace('<joint name="q3"/>',
                          f'<joint name="q3" limited="true" range="{low} {high}"/>')
    assert limited != xml
    path = tmp_path / "three_link_limited.xml"
    path.write_text(limited)
    return str(path)


def test_a_path_that_needs_a_joint_beyond_its_range_is_refused_naming_it_and_the_time(tmp_path):
    arm = {"mjcf": _three_link_with_range(tmp_path, -0.1, 0.65), "tool": "tool"}
    with pytest.raises(UserError, match=r"trajectory: joint 'q3' leaves its range "
                                        r"\[-0.1, 0.65\] at t = \d+\.\d{3} s"):
        build(shipped("arms/three_link_circle.yaml", **{"plant.arm": arm}))


def test_a_range_the_path_stays_inside_lets_it_run(tmp_path):
    arm = {"mjcf": _three_link_with_range(tmp_path, -3.0, 3.0), "tool": "tool"}
    build(shipped("arms/three_link_circle.yaml", duration=0.2, **{"plant.arm": arm}))
