"""What the docs' arms page (docs/arms.md) shows and tells works as shown: the spatial arm's
figure is drawn from a log, and the snippet that swaps a MuJoCo Menagerie arm's servos for
motors gives a model that afsmc drives and that Pinocchio and MuJoCo agree on."""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from PIL import Image

from afsmc import log as mcaplog
from afsmc.arm.chain import ArmError, ArmSource, load_arm
from afsmc.check.pinocchio_model import PinocchioArm
from afsmc.cli import main
from afsmc.scenario.shipped import scenario_path
from afsmc.view.run_figure import chain_points, run_figure

ARMS_PAGE = Path(__file__).resolve().parents[1] / "docs" / "arms.md"


def _short_log(tmp_path, relative: str, duration: float, **plant) -> Path:
    raw = yaml.safe_load(scenario_path(relative).read_text())
    raw["duration"] = duration
    raw.setdefault("plant", {}).update(plant)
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
    out = run_figure(ur5e_log, tmp_path / "arm.png")
    with Image.open(out) as png:
        assert png.format == "PNG" and png.size[0] > png.size[1] > 300
    assert out.stat().st_size < 200_000


@pytest.mark.parametrize("scenario", ["arms/three_link_circle.yaml",
                                      "paper/step3_2_afsmc80.yaml"])
def test_the_figure_draws_a_planar_arm_in_its_plane(tmp_path, scenario):
    log = _short_log(tmp_path, scenario, 0.05)
    data = mcaplog.read(log)
    r = data.result
    tool = "tool"
    points = chain_points(data.model_xml, tuple(r.info["joints"]), tool, r.q[:1])
    axes = list(r.info["task_axes"])
    np.testing.assert_allclose(points[0, -1, axes], r.x[0], atol=1e-12)  # the plane's axes
    with Image.open(run_figure(log, tmp_path / "arm.png")) as png:
        assert png.format == "PNG"


# A Menagerie-style arm: servos from default classes (<position> with a forcerange, an affine
# <general>, a <position> limited by its joint's actuatorfrcrange), a rotated base without joints
MENAGERIE_LIKE = """<mujoco model="like">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 1 0" damping="1" armature="0.1"/>
    <position kp="500" ctrlrange="-3 3"/>
    <default class="big"><position forcerange="-150 150"/></default>
    <default class="small">
      <general dyntype="none" biastype="affine" gainprm="300" biasprm="0 -300 -30"
               forcerange="-28 28" ctrlrange="-3 3"/>
    </default>
  </default>
  <worldbody>
    <body name="base" euler="0 0 1.2" pos="0.1 0 0">
      <inertial mass="4" pos="0 0 0" diaginertia="0.01 0.01 0.01"/>
      <body name="shoulder" pos="0.05 0.02 0.16">
        <inertial mass="3" pos="0 0 0.05" diaginertia="0.02 0.02 0.01"/>
        <joint name="pan" axis="0 0 1"/>
        <body name="upper" pos="0 0.1 0.05">
          <inertial mass="4" pos="0.2 0 0" diaginertia="0.01 0.1 0.1"/>
          <joint name="lift" actuatorfrcrange="-100 100"/>
          <body name="fore" pos="0.4 0 0">
            <inertial mass="2" pos="0.15 0 0" diaginertia="0.005 0.05 0.05"/>
            <joint name="elbow"/>
            <site name="tool" pos="0.35 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position class="big" name="pan" joint="pan"/>
    <position name="lift" joint="lift"/>
    <general class="small" name="elbow" joint="elbow"/>
  </actuator>
</mujoco>
"""


def _docs_snippet() -> str:
    text = ARMS_PAGE.read_text(encoding="utf-8")
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "set_to_motor" in b]
    assert len(blocks) == 1, "one python block of docs/arms.md swaps servos for motors"
    return blocks[0]


def test_the_docs_menagerie_snippet_swaps_every_servo_for_a_motor(tmp_path, monkeypatch):
    snippet = _docs_snippet()
    src, dst = re.search(r'src, dst = "([^"]+)", "([^"]+)"', snippet).groups()
    (tmp_path / src).write_text(MENAGERIE_LIKE)
    with pytest.raises(ArmError, match="is not a torque motor"):
        load_arm(ArmSource("like", tmp_path / src, "tool"))
    monkeypatch.chdir(tmp_path)
    exec(compile(snippet, "docs/arms.md", "exec"), {})
    model, chain = load_arm(ArmSource("like", tmp_path / dst, "tool"))
    assert chain.joints == ("pan", "lift", "elbow")
    np.testing.assert_array_equal(model.actuator_ctrlrange, [[-150, 150], [-100, 100],
                                                             [-28, 28]])
    assert not model.actuator_biastype.any() and not model.actuator_dyntype.any()
    np.testing.assert_array_equal(model.actuator_gainprm[:, 0], 1.0)
    # the same arm in the world: every body where it was, at any joint angles
    before = mujoco.MjModel.from_xml_string(MENAGERIE_LIKE)
    da, db = mujoco.MjData(before), mujoco.MjData(model)
    for q in np.random.default_rng(0).uniform(-2, 2, (5, 3)):
        da.qpos[:], db.qpos[:] = q, q
        mujoco.mj_kinematics(before, da)
        mujoco.mj_kinematics(model, db)
        np.testing.assert_allclose(db.xpos[2:], da.xpos[2:], atol=1e-6)
        np.testing.assert_allclose(db.site_xpos, da.site_xpos, atol=1e-6)
    # and Pinocchio reads it as MuJoCo does (the check folds the base's rotation into its child)
    pin = PinocchioArm.build((tmp_path / dst).read_text(), chain)
    assert max(pin.compare(states=20).values()) < 1e-9
