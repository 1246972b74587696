"""The log's 3D scene as a viewer draws it: the /tf frame chain and the payload entity."""

from __future__ import annotations

import numpy as np
import pytest
from google.protobuf import descriptor_pool, message_factory
from google.protobuf.descriptor_pb2 import FileDescriptorSet

from afsmc.arm.kinematics import link_points
from afsmc.arm.params import ArmParams
from afsmc.log import contract as S
from afsmc.log.scene import viewer_messages
from afsmc.scenario.build import run
from foxglove import messages as fm

from .helpers import shipped

GRASP, RELEASE = 0.3, 0.7


def _decoder(schema):
    """The protobuf class of a foxglove schema, from the FileDescriptorSet the log stores."""
    pool = descriptor_pool.DescriptorPool()
    for file in FileDescriptorSet.FromString(bytes(schema.get_schema().data)).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.get_schema().name))


FrameTransforms, SceneUpdate = _decoder(fm.FrameTransforms), _decoder(fm.SceneUpdate)


@pytest.fixture(scope="module")
def grasp_run():
    scn = shipped("payload_grasp.yaml", duration=1.0,
                  **{"plant.events": [{"t": GRASP, "grasp": {"mass": 2.0, "offset": [0.1, 0.05]}},
                                      {"t": RELEASE, "release": True}]})
    result = run(scn)
    arm = ArmParams(L1=scn.plant.L1, L2=scn.plant.L2, m1=scn.plant.m1, m2=scn.plant.m2)
    return result, arm, viewer_messages(result, result.steps,
                                        model_xml=str(result.info["model_xml"]),
                                        viewer_rate=50.0)


def _rotation(q) -> np.ndarray:
    w, x, y, z = q.w, q.x, q.y, q.z
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _world_poses(msg: FrameTransforms) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each frame's world (position, rotation), composing the transforms along the tree."""
    poses = {"world": (np.zeros(3), np.eye(3))}
    for tf in msg.transforms:  # parents come first in a chain
        p, r = poses[tf.parent_frame_id]
        t = tf.translation
        poses[tf.child_frame_id] = (p + r @ np.array([t.x, t.y, t.z]), r @ _rotation(tf.rotation))
    return poses


def test_the_paper_arms_tf_is_its_body_chain_and_composes_to_its_kinematics(grasp_run):
    """The paper's arm is drawn from its model as every arm is: world -> link1 -> link2 ->
    payload, and the frames land where the closed-form kinematics put the links."""
    result, arm, messages = grasp_run
    tfs = [(ns, FrameTransforms.FromString(b)) for ns, topic, b in messages if topic == S.TF]
    assert len(tfs) == 51
    for ns, msg in tfs:
        assert [(t.parent_frame_id, t.child_frame_id) for t in msg.transforms] == [
            (S.WORLD_FRAME, "link1"), ("link1", "link2"), ("link2", "payload")]
        k = int(np.argmin(np.abs(result.t - ns * 1e-9)))
        elbow, tip = link_points(result.q[k], arm)
        poses = _world_poses(msg)
        x_z = [0, 2]
        np.testing.assert_allclose(poses["link1"][0], 0.0, atol=1e-15)
        np.testing.assert_allclose(poses["link2"][0][x_z], elbow[0], atol=1e-12)
        p, r = poses["link2"]
        np.testing.assert_allclose((p + r @ [arm.L2, 0.0, 0.0])[x_z], tip[0], atol=1e-12)
        a12 = result.q[k].sum()  # link 2's x axis points along the absolute angle q1 + q2
        np.testing.assert_allclose(r[:, 0], [np.cos(a12), 0, np.sin(a12)], atol=1e-12)


def test_the_payload_and_the_tool_point_show_only_while_held(grasp_run):
    _, arm, messages = grasp_run
    tool_at = None
    for ns, topic, data in messages:
        if topic == S.TF:
            assert "tool" not in {t.child_frame_id for t in FrameTransforms.FromString(data)
                                  .transforms}  # a frame would stay in the view forever
        if topic != S.SCENE:
            continue
        update = SceneUpdate.FromString(data)
        payload = [e for e in update.entities if e.id == S.PAYLOAD_ENTITY]
        deleted = [d.id for d in update.deletions]
        t = ns * 1e-9
        if GRASP <= t < RELEASE:
            assert len(payload) == 1 and deleted == []
            entity = payload[0]
            assert entity.frame_id == "link2" and entity.frame_locked  # the grasp's body
            assert [x.text for x in entity.texts] == [S.TOOL_LABEL]
            tool_at = [(s.pose.position.x, s.pose.position.z) for s in entity.spheres]
        else:
            assert payload == [] and deleted == [S.PAYLOAD_ENTITY], t
    # the payload and the tool point at the offset from the link-2 tip (the paper's arm
    # measures the contact point)
    assert tool_at is not None
    np.testing.assert_allclose(tool_at, [(arm.L2 + 0.1, 0.05)] * 2, atol=1e-12)


def test_the_tool_point_drawn_is_the_measured_point(grasp_run):
    result, _, messages = grasp_run
    ns = 500_000_000  # held
    tf = next(FrameTransforms.FromString(b) for t, topic, b in messages
              if t == ns and topic == S.TF)
    scene = next(SceneUpdate.FromString(b) for t, topic, b in messages
                 if t == ns and topic == S.SCENE)
    p, r = _world_poses(tf)["link2"]
    point = next(e for e in scene.entities if e.id == S.PAYLOAD_ENTITY).spheres[1].pose.position
    drawn = p + r @ np.array([point.x, point.y, point.z])
    k = int(np.searchsorted(result.t, 0.5))
    np.testing.assert_allclose(drawn[[0, 2]], result.x[k], atol=1e-12)
    assert abs(drawn[1]) < 1e-15


@pytest.fixture(scope="module", params=["arms/three_link_circle.yaml", "arms/puma_circle.yaml"])
def arm_run(request):
    from afsmc.scenario.build import run as run_arm

    result = run_arm(shipped(request.param, duration=0.1))
    xml = str(result.info["model_xml"])
    return result, xml, viewer_messages(result, result.steps, model_xml=xml, viewer_rate=50.0)


def test_an_arms_tf_is_its_body_tree_and_composes_to_mujocos_world_poses(arm_run):
    import mujoco

    result, xml, messages = arm_run
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    names = ["world"] + [model.body(b).name for b in range(1, model.nbody)]
    qpos = [model.jnt_qposadr[model.joint(j).id] for j in result.info["joints"]]
    tfs = [(ns, FrameTransforms.FromString(b)) for ns, topic, b in messages if topic == S.TF]
    assert len(tfs) == 6  # 50 Hz over [0, 0.1] s
    for ns, msg in tfs:
        assert [(t.parent_frame_id, t.child_frame_id) for t in msg.transforms] == [
            (names[model.body_parentid[b]], names[b]) for b in range(1, model.nbody)]
        assert any(t.parent_frame_id != "world" for t in msg.transforms)  # a tree, not a star
        k = int(np.argmin(np.abs(result.t - ns * 1e-9)))
        data.qpos[qpos] = result.q[k]
        mujoco.mj_kinematics(model, data)
        poses = _world_poses(msg)
        for b in range(1, model.nbody):
            p, r = poses[names[b]]
            np.testing.assert_allclose(p, data.xpos[b], rtol=0, atol=1e-12)
            np.testing.assert_allclose(r, data.xmat[b].reshape(3, 3), rtol=0, atol=1e-12)


def test_every_entity_of_an_arms_scene_is_drawn_in_a_frame_its_tf_gives(arm_run):
    _, _, messages = arm_run
    frames = {"world"}
    for _, topic, b in messages:
        if topic == S.TF:
            frames |= {t.child_frame_id for t in FrameTransforms.FromString(b).transforms}
    drawn = {e.frame_id for _, topic, b in messages if topic == S.SCENE
             for e in SceneUpdate.FromString(b).entities}
    assert drawn <= frames
    assert len(drawn - {"world"}) >= 3  # the links are drawn, each in its own body's frame
