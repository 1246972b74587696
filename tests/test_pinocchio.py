"""The independent check: Pinocchio, built from the same MJCF, agrees with MuJoCo on any arm."""

from __future__ import annotations

import pytest

from afsmc.arm.chain import SHIPPED_ARMS, Chain, arm_source
from afsmc.arm.estimate import Payload3, arm_spec
from afsmc.arm.mjcf import exact_xml
from afsmc.check.pinocchio_model import PINOCCHIO_TOLERANCE, PinocchioArm, PinocchioError

pytest.importorskip("pinocchio")


def _arm(name: str, payload: Payload3 | None = None):
    source = arm_source(name)
    spec = arm_spec(source, payload=payload)
    return spec, PinocchioArm.build(exact_xml(spec), Chain.of(spec.compile(), source.tool))


@pytest.mark.parametrize("name", list(SHIPPED_ARMS))
def test_pinocchio_and_mujoco_agree_on_m_bias_jacobian_and_forward_dynamics(name):
    _, arm = _arm(name)
    residuals = arm.compare(states=100, seed=3)
    assert max(residuals.values()) < PINOCCHIO_TOLERANCE, residuals


def test_they_agree_with_a_payload_held_off_the_tool_axis():
    _, arm = _arm("puma560", Payload3(1.0, (0.02, 0.0, 0.05)))
    assert max(arm.compare(states=50).values()) < PINOCCHIO_TOLERANCE


@pytest.mark.parametrize("name", ["two_link_elbow", "puma560", "ur5e"])
def test_a_one_percent_mass_edit_in_the_mujoco_model_fails_the_check(name):
    spec, arm = _arm(name)
    edited = spec.compile()
    edited.body_mass[2] *= 1.01
    residuals = arm.compare(states=20, model=edited)
    assert residuals["M"] > 100 * PINOCCHIO_TOLERANCE
    assert residuals["forward_dynamics"] > 100 * PINOCCHIO_TOLERANCE


def test_joint_damping_is_added_to_pinocchios_bias_where_its_rnea_lacks_it():
    spec = arm_spec(arm_source("ur5e"))
    for joint in spec.joints:
        joint.damping = [0.5, 0, 0]
    arm = PinocchioArm.build(exact_xml(spec), Chain.of(spec.compile(), "tool"))
    assert max(arm.compare(states=30).values()) < PINOCCHIO_TOLERANCE


def test_an_inertia_derived_from_geoms_is_compared_as_mujoco_compiled_it():
    xml = """<mujoco><worldbody><body name="a"><joint name="j" axis="0 1 0"/>
      <geom type="box" size="0.2 0.03 0.02" pos="0.2 0 0" density="2700"/>
      <site name="tip" pos="0.4 0 0"/></body></worldbody>
      <actuator><motor joint="j"/></actuator></mujoco>"""
    import mujoco

    model = mujoco.MjModel.from_xml_string(xml)
    arm = PinocchioArm.build(xml, Chain.of(model, "tip"))
    assert max(arm.compare(states=30).values()) < PINOCCHIO_TOLERANCE


def test_friction_loss_is_refused_with_the_joint_named():
    spec = arm_spec(arm_source("three_link"))
    spec.joint("q2").frictionloss = 0.1
    with pytest.raises(PinocchioError, match="joint 'q2': frictionloss"):
        PinocchioArm.build(exact_xml(spec), Chain.of(spec.compile(), "tool"))


def test_check_model_arm_prints_each_residual_and_exits_0(capsys):
    from afsmc.cli import main

    assert main(["check-model", "--arm", "ur5e", "--samples", "20"]) == 0
    out = capsys.readouterr().out
    for name in ("M ", "bias", "J ", "forward_dynamics"):
        assert name in out
    assert out.strip().endswith("ok")


def test_random_states_of_a_colliding_arm_compare_its_smooth_dynamics():
    """Constraints are off for random states (they may collide); the model given is untouched."""
    spec = arm_spec(arm_source("three_link"))
    spec.option.disableflags = 0  # contacts on
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = 1, 1
    model = spec.compile()
    arm = PinocchioArm.build(exact_xml(spec), Chain.of(model, "tool"))
    assert max(arm.compare(states=50).values()) < PINOCCHIO_TOLERANCE
    assert arm.model.opt.disableflags == 0


FIXED_BASE = """<mujoco><option gravity="0 0 -9.81"/><worldbody>
<body name="base" pos="0.1 0.05 0.2" euler="0 30 90"><geom size="0.05" mass="2"/>
 <body name="l1" pos="0 0.1 0.1" euler="90 0 0"><joint name="j1" axis="0 0 1"/>
  <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
  <body name="l2" pos="0.3 0 0"><joint name="j2" axis="0 1 0"/>
   <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
   <site name="tool" pos="0.3 0 0"/></body></body></body></worldbody>
<actuator><motor joint="j1"/><motor joint="j2"/></actuator></mujoco>"""


def test_a_rotated_fixed_base_agrees_with_mujoco_though_the_parser_drops_its_rotation(
        monkeypatch):
    import mujoco

    from afsmc.arm.chain import Chain
    from afsmc.check import pinocchio_model as P

    chain = Chain.of(mujoco.MjModel.from_xml_string(FIXED_BASE), "tool")
    folded = P.PinocchioArm.build(FIXED_BASE, chain).compare(states=30)
    assert max(folded.values()) < 1e-12, folded
    monkeypatch.setattr(P, "_fold_fixed_bases", lambda spec, model: None)
    raw = P.PinocchioArm.build(FIXED_BASE, chain).compare(states=30)
    assert raw["J"] > 1e-3  # the parser's limit is real: without the fold they disagree
