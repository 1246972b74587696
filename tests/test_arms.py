"""Any arm: the chain read from an MJCF file, the refusals, the shipped arms, the nominal model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm.chain import SHIPPED_ARMS, ArmError, Chain, arm_source, load_arm
from afsmc.arm.estimate import PAYLOAD_BODY, Misestimate, Payload3, arm_spec
from afsmc.arm.mjcf import models_dir
from afsmc.errors import UserError


def _mjcf(body: str, actuator: str = "", extra: str = "") -> str:
    return f"""<mujoco><option gravity="0 0 -9.81"/>{extra}<worldbody>{body}</worldbody>
    <actuator>{actuator}</actuator></mujoco>"""


ONE_LINK = '<body name="a"><joint name="j" axis="0 1 0"/><geom size="0.05" mass="1"/>' \
           '<site name="tip" pos="0.3 0 0"/></body>'


def _chain(xml: str, tool: str = "tip") -> Chain:
    return Chain.of(mujoco.MjModel.from_xml_string(xml), tool, where="robot.xml")


def test_the_shipped_arms_are_files_of_this_source_tree():
    for file, _ in SHIPPED_ARMS.values():
        assert (models_dir() / file).is_file(), file
    assert models_dir().parent.joinpath("afsmc").is_dir()


@pytest.mark.parametrize("name, n, m", [("two_link_elbow", 2, 2), ("three_link", 3, 2),
                                        ("puma560", 6, 3), ("ur5e", 6, 3)])
def test_a_shipped_arm_has_its_joints_its_motors_and_a_task_space_of_its_dimension(name, n, m):
    model, chain = load_arm(arm_source(name))
    assert (chain.n, chain.m) == (n, m)
    assert sorted(chain.actuator.tolist()) == list(range(model.nu))
    if m == 2:  # planar arms move in world x-z, as the paper's arm does
        assert chain.axes == (0, 2)


def test_the_puma_at_zero_angles_puts_its_flange_where_the_standard_dh_model_does():
    model, _ = load_arm(arm_source("puma560"))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    # Corke's PUMA 560 at qz: flange at (a2 + ..., -d3, d4) = (0.4521, -0.15005, 0.4318)
    np.testing.assert_allclose(data.site("flange").xpos, [0.4521, -0.15005, 0.4318], atol=1e-12)


def test_the_ur5e_at_zero_angles_puts_its_flange_where_the_published_dh_model_does():
    model, _ = load_arm(arm_source("ur5e"))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    # x = a2 + a3, y = -(d4 + d6), z = d1 - d5
    np.testing.assert_allclose(data.site("flange").xpos, [-0.8172, -0.2329, 0.0628], atol=1e-12)


@pytest.mark.parametrize("name", ["three_link", "puma560", "ur5e"])
def test_the_tool_jacobian_is_the_derivative_of_the_tool_point(name):
    model, chain = load_arm(arm_source(name))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    q = rng.uniform(-2, 2, model.nq)

    def x(qq):
        data.qpos[:] = qq
        mujoco.mj_kinematics(model, data)
        return chain.tool_position(data)

    h = 1e-6
    fd = np.stack([(x(q + h * e) - x(q - h * e)) / (2 * h) for e in np.eye(model.nq)], axis=1)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    np.testing.assert_allclose(chain.jacobian(model, data), fd, atol=1e-8)


def test_the_jacobian_rate_is_the_time_derivative_of_the_jacobian():
    model, chain = load_arm(arm_source("puma560"))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(2)
    q, qd = rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6)

    def jac(qq):
        data.qpos[:], data.qvel[:] = qq, qd
        mujoco.mj_forward(model, data)
        return chain.jacobian(model, data)

    h = 1e-6
    fd = (jac(q + h * qd) - jac(q - h * qd)) / (2 * h)
    jac(q)
    np.testing.assert_allclose(chain.jacobian_dot(model, data), fd, atol=1e-7)


def test_a_position_servo_is_refused_naming_the_actuator_and_its_joint():
    xml = _mjcf(ONE_LINK, '<position name="servo" joint="j" kp="100"/>')
    with pytest.raises(ArmError, match=r"robot\.xml: actuator 'servo' on joint 'j' is not a"):
        _chain(xml)


def test_a_floating_base_is_refused_naming_the_joint_and_its_body():
    xml = _mjcf('<body name="base"><freejoint name="root"/><geom size="0.1" mass="1"/>'
                f'{ONE_LINK}</body>', '<motor joint="j"/>')
    with pytest.raises(ArmError, match="joint 'root' of body 'base' is a free joint"):
        _chain(xml)


def test_a_tendon_is_refused_naming_it():
    xml = _mjcf(ONE_LINK, '<motor joint="j"/>',
                '<tendon><fixed name="cable"><joint joint="j" coef="1"/></fixed></tendon>')
    with pytest.raises(ArmError, match="tendon 'cable'"):
        _chain(xml)


def test_a_ball_joint_is_refused_naming_it():
    xml = _mjcf('<body name="a"><joint name="wrist" type="ball"/><geom size="0.05" mass="1"/>'
                '<site name="tip" pos="0.3 0 0"/></body>')
    with pytest.raises(ArmError, match="joint 'wrist' of body 'a' is a ball joint"):
        _chain(xml)


def test_a_joint_without_a_motor_and_an_unknown_tool_are_refused():
    with pytest.raises(ArmError, match="joint 'j' has no motor actuator"):
        _chain(_mjcf(ONE_LINK))
    with pytest.raises(ArmError, match="tool 'flange' is neither a site nor a body"):
        _chain(_mjcf(ONE_LINK, '<motor joint="j"/>'), tool="flange")


def test_a_refusal_is_a_user_error_and_so_one_line_and_exit_code_2():
    with pytest.raises(UserError) as info:
        _chain(_mjcf(ONE_LINK, '<position joint="j" kp="1"/>'))
    assert "\n" not in str(info.value)


def test_an_unknown_shipped_arm_lists_the_shipped_ones():
    with pytest.raises(ArmError, match=r"plant\.arm: unknown arm 'puma'.*puma560"):
        arm_source("puma")


def test_a_body_can_be_the_tool():
    chain = _chain(_mjcf(ONE_LINK, '<motor joint="j"/>'), tool="a")
    assert (chain.tool_kind, chain.joints, chain.axes) == ("body", ("j",), (0, 2))


def test_a_payload_at_the_tool_adds_its_mass_at_the_offset_in_the_tool_frame():
    source = arm_source("ur5e")
    bare = arm_spec(source).compile()
    held = arm_spec(source, payload=Payload3(1.5, (0.0, 0.0, 0.05))).compile()
    assert held.body(PAYLOAD_BODY).mass[0] == 1.5
    assert bare.body(PAYLOAD_BODY).mass[0] == 0.0
    data = mujoco.MjData(held)
    mujoco.mj_kinematics(held, data)
    # the tool's z axis (flange z) carries the offset
    expected = data.site("tool").xpos + data.site("tool").xmat.reshape(3, 3) @ [0, 0, 0.05]
    np.testing.assert_allclose(data.body(PAYLOAD_BODY).xpos, expected, atol=1e-12)


def test_the_nominal_model_scales_masses_inertias_and_lengths():
    source = arm_source("puma560")
    true = arm_spec(source).compile()
    nominal = arm_spec(source, misestimate=Misestimate(mass_scale=0.85, length_scale=1.05,
                                                       body_mass_scale=(("link2", 2.0),))).compile()
    link2, link3 = true.body("link2").id, true.body("link3").id
    assert nominal.body_mass[link3] == pytest.approx(0.85 * true.body_mass[link3])
    assert nominal.body_mass[link2] == pytest.approx(1.7 * true.body_mass[link2])
    np.testing.assert_allclose(nominal.body_inertia[link3],
                               0.85 * 1.05**2 * true.body_inertia[link3])
    np.testing.assert_allclose(nominal.body_pos[link3], 1.05 * true.body_pos[link3])
    np.testing.assert_allclose(nominal.site_pos[nominal.site("tool").id],
                               1.05 * true.site_pos[true.site("tool").id])


def test_a_nominal_edit_of_a_missing_body_names_it():
    with pytest.raises(ArmError, match="no body named 'link9'"):
        arm_spec(arm_source("puma560"), misestimate=Misestimate(body_mass_scale=(("link9", 1),)))


def test_a_scaled_inertia_on_the_triangle_inequalitys_edge_still_compiles():
    """The PUMA's link3 has A + C = B (to the last digit); a scale of 1.5 x 1.056 x 0.942 x
    0.871^2 rounds B one ulp above A + C, which MuJoCo refuses unless it is kept on the edge."""
    source = arm_source("puma560")
    true = arm_spec(source).compile().body_inertia[3]
    assert true[0] + true[2] == pytest.approx(true[1], abs=1e-15)
    e = Misestimate(mass_scale=1.0559652662860617, inertia_scale=0.9419669337238605,
                    length_scale=0.8709412767292195, body_mass_scale=(("link3", 1.5),))
    nominal = arm_spec(source, misestimate=e).compile().body_inertia[3]
    k = 1.5 * 1.0559652662860617 * 0.9419669337238605 * 0.8709412767292195**2
    np.testing.assert_allclose(nominal, k * true, rtol=1e-12)
