"""The MCAP log contract: round trip, schemas, descriptors, attachments, atomicity."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from afsmc import log as mcaplog
from afsmc.arm.params import ArmParams, Payload
from afsmc.check.model_check import compare_model, sample_states
from afsmc.log import contract as S
from afsmc.log.logged_run import run_and_log

from .helpers import shipped


@pytest.fixture(scope="module")
def grasp_log(tmp_path_factory):
    scn = shipped("payload_grasp.yaml", duration=1.0,
                  **{"plant.events": [{"t": 0.3, "grasp": {"mass": 2.0, "offset": [0.1, 0.05]}},
                                      {"t": 0.7, "release": True}]})
    path = tmp_path_factory.mktemp("logs") / "grasp.mcap"
    return run_and_log(scn, path), scn


def test_a_log_reads_back_into_the_same_arrays(grasp_log):
    logged, _ = grasp_log
    data = mcaplog.read(logged.path)
    r, back = logged.result, data.result
    assert back.steps == r.steps == 2001
    for key, value in r.series.items():
        np.testing.assert_array_equal(back.series[key], value, err_msg=key)
    for key, value in r.terms.items():
        np.testing.assert_array_equal(back.terms[key], value, err_msg=key)
    np.testing.assert_array_equal(back.state, r.state)
    assert back.state_labels == r.state_labels
    np.testing.assert_array_equal(back.t, r.t)
    assert [e.kind for e in back.events] == ["grasp", "release", "status"]
    assert data.metadata[S.METADATA_RUN]["status"] == "ok"
    assert data.metadata[S.METADATA_RUN]["mujoco_version"] == mujoco.__version__
    assert float(data.metadata[S.METADATA_METRICS]["max_abs_e_x"]) == logged.metrics["max_abs_e_x"]


def test_every_topic_of_the_contract_is_present_with_its_schema(grasp_log):
    data = mcaplog.read(grasp_log[0].path)
    assert data.topics == {
        "/joint_states": "foxglove.JointStates", "/tf": "foxglove.FrameTransforms",
        "/scene": "foxglove.SceneUpdate", "/events": "foxglove.Log", "/task": "afsmc.Task",
        "/control": "afsmc.Control", "/adaptation": "afsmc.Adaptation",
        "/disturbance": "afsmc.Disturbance"}
    counts = data.message_counts
    assert all(counts[t] == 2001 for t in S.DATA_TOPICS)


def test_every_afsmc_message_decodes_through_its_embedded_schema_with_the_contract_fields(
        grasp_log):
    logged, _ = grasp_log
    r = logged.result
    expected = {S.TASK: [f.name for f in S.task_fields()],
                S.CONTROL: [f.name for f in S.control_fields(tuple(r.terms))],
                S.ADAPTATION: ["t", "state"],
                S.DISTURBANCE: [f.name for f in S.disturbance_fields()]}
    seen = dict.fromkeys(expected, 0)
    with open(logged.path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
                topics=list(expected)):
            assert channel.message_encoding == schema.encoding == "protobuf"
            assert schema.name == S.SCHEMA_NAMES[channel.topic]
            assert [fd.name for fd in decoded.DESCRIPTOR.fields] == expected[channel.topic]
            assert message.log_time == round(decoded.t * 1e9)
            if channel.topic == S.ADAPTATION:
                assert [fd.name for fd in decoded.state.DESCRIPTOR.fields] == list(
                    r.state_labels)
            seen[channel.topic] += 1
    assert all(count == 2001 for count in seen.values())


def test_the_bulk_joint_states_are_the_bytes_of_foxglove_sdks_own_encoder():
    from afsmc.log.encode import _joint_states
    from foxglove import messages as fm

    rng = np.random.default_rng(3)
    ns = np.array([0, 500_000, 1_000_000_000, 3_250_000_000, 127_999_999_999])
    q, qd, tau = (rng.standard_normal((5, 2)) for _ in range(3))
    q[0] = 0.0  # zero doubles are written, zero integers are not
    for k, data in enumerate(_joint_states(5, ns, q, qd, tau)):
        sec, nanos = divmod(int(ns[k]), 1_000_000_000)
        assert data == fm.JointStates(timestamp=fm.Timestamp(sec, nanos), joints=[
            fm.JointState(name=name, position=q[k, i], velocity=qd[k, i], effort=tau[k, i])
            for i, name in enumerate(S.JOINT_NAMES)]).encode()


def test_rows_encode_any_double_exactly_and_varints_of_every_length():
    from google.protobuf import descriptor_pool, message_factory
    from google.protobuf.descriptor_pb2 import FileDescriptorSet

    from afsmc.log.encode import _fields
    from afsmc.log.rows import RowEncoder, varint, varint_columns

    values = np.array([0, 1, 127, 128, 16383, 16384, 2**34, 2**35 - 1])
    cols, lengths = varint_columns(values, width=5)
    for v, row, length in zip(values.tolist(), cols, lengths, strict=True):
        assert row[:length].tobytes() == varint(v)
    pool = descriptor_pool.DescriptorPool()
    for file in FileDescriptorSet.FromString(S.descriptor_set(S.TASK)).file:
        pool.Add(file)
    Task = message_factory.GetMessageClass(pool.FindMessageTypeByName("afsmc.Task"))
    rng = np.random.default_rng(0)
    special = [0.0, -0.0, 5e-324, 1.7976931348623157e308, 1 / 3]
    t = np.array([*special, *rng.standard_normal(3)])
    vec = rng.standard_normal((8, 2)) * 10.0 ** rng.integers(-300, 300, (8, 2))
    quat = rng.standard_normal((8, 4))
    rows = _fields(RowEncoder(8), S.task_fields(), [t, *([vec] * 6), quat, quat]).rows()
    for k, data in enumerate(rows):
        msg = Task.FromString(data)
        assert msg.t == t[k] and list(msg.e) == vec[k].tolist() and list(msg.x) == vec[k].tolist()
        assert list(msg.orientation) == list(msg.orientation_des) == quat[k].tolist()


def test_protobuf_channels_decode_through_the_descriptors_in_the_file(grasp_log):
    counts: dict[str, int] = {}
    frames: set[str] = set()
    with open(grasp_log[0].path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _message, decoded in reader.iter_decoded_messages(
                topics=["/tf", "/scene", "/joint_states", "/events"]):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/tf":
                frames |= {t.child_frame_id for t in decoded.transforms}
            if channel.topic == "/joint_states":
                assert [j.name for j in decoded.joints] == ["q1", "q2"]
    assert counts["/tf"] == counts["/scene"] == 51  # 50 Hz over [0, 1] s, both ends
    assert counts["/joint_states"] == 2001 and counts["/events"] == 3
    assert frames == {"link1", "link2", "payload"}  # the tool point is a scene entity (test_scene)


def test_the_attached_model_compiles_and_is_the_true_arm(grasp_log):
    logged, scn = grasp_log
    data = mcaplog.read(logged.path)
    model = mujoco.MjModel.from_xml_string(data.model_xml)
    arm = ArmParams(L1=scn.plant.L1, L2=scn.plant.L2, m1=scn.plant.m1, m2=scn.plant.m2)
    assert compare_model(model, arm, sample_states(20)).worst < 1e-8
    assert "name: payload_grasp" in data.scenario_yaml
    assert "t: 0.3" in data.scenario_yaml  # the resolved scenario, overrides included


def test_a_thinned_log_keeps_every_nth_step(tmp_path):
    logged = run_and_log(shipped("paper/step3_2_afsmc80.yaml", duration=0.5,
                                 **{"log.every": 10}), tmp_path / "thin.mcap")
    back = mcaplog.read(logged.path).result
    assert back.steps == 101
    np.testing.assert_array_equal(back.q, logged.result.q[::10])


def test_non_finite_rows_never_reach_the_file(tmp_path):
    logged = run_and_log(shipped("paper/step1_smc.yaml", duration=0.1), None)
    r = logged.result
    r.series["tau"][60] = np.inf
    path = mcaplog.write(tmp_path / "nan.mcap", r, scenario_yaml="name: x\n", model_xml=None,
                         metrics={})
    assert mcaplog.read(path).result.steps == 60


def test_a_failed_write_leaves_no_file_behind(tmp_path, monkeypatch):
    from afsmc.log.encode import EncodedRun

    logged = run_and_log(shipped("paper/step1_smc.yaml", duration=0.1), None)

    def boom(self, logs, **kwargs):  # half of the messages, then Ctrl-C
        logs[S.TASK](self.data[S.TASK][0], self.ns[0])
        raise KeyboardInterrupt

    monkeypatch.setattr(EncodedRun, "replay", boom)
    with pytest.raises(KeyboardInterrupt):
        mcaplog.write(tmp_path / "half.mcap", logged.result, scenario_yaml="", model_xml=None,
                      metrics={})
    assert list(tmp_path.iterdir()) == []


def test_a_grasp_really_changes_the_plant_and_shows_in_the_error():
    scn = shipped("payload_grasp.yaml", duration=7.0)
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    setup = build(scn)
    result = simulate(**setup.simulate_kwargs())
    plant = setup.plant
    # the plant's model now holds the released state again; grasp by hand to inspect it
    plant.set_payload(Payload(2.0, (0.1, 0.0)))
    assert plant.model.body_mass[plant.ids.payload] == 2.0
    np.testing.assert_allclose(plant.model.site_pos[plant.ids.tool_site], [0.9, 0, 0])
    k = round(4.0 / scn.dt)
    jump = np.linalg.norm(result.e[k] - result.e[k - 1])
    assert jump == pytest.approx(0.1, abs=0.01)  # the measured point moved 0.1 m along link 2
    before = np.abs(result.tau[k - 2000:k, 0]).mean()
    during = np.abs(result.tau[k + 1000:k + 3000, 0]).mean()
    assert during > before + 15.0  # 2 kg at ~1 m more gravity load on joint 1
    late = (result.t > 6.0) & (result.t < 7.0)  # the release happens at the last row
    assert np.abs(result.e[late]).max() < 1e-3  # and the controller recovers while holding it


def test_the_tool_change_moves_themeasured_point_by_015_m():
    from afsmc.scenario.build import run

    result = run(shipped("tool_change.yaml", duration=4.0))
    k = round(3.0 / 0.0005)
    assert np.linalg.norm(result.e[k] - result.e[k - 1]) == pytest.approx(0.15, abs=0.01)
    assert np.abs(result.e[-200:]).max() < 1e-3


def test_the_shipped_foxglove_layout_plots_topics_of_the_contract():
    from pathlib import Path

    layout = json.loads((Path(__file__).parents[1] / "foxglove" / "layout.json").read_text())
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    assert paths and all(p.split(".")[0] in S.TOPICS for p in paths)
    assert any(k.startswith("3D!") for k in layout["configById"])


def test_ctrl_c_during_a_write_finishes_the_file_then_raises(tmp_path, monkeypatch):
    import os
    import signal

    from afsmc.log.encode import EncodedRun

    logged = run_and_log(shipped("paper/step1_smc.yaml", duration=0.1), None)
    replay = EncodedRun.replay

    def ctrl_c_midway(self, logs, **kwargs):  # the key is pressed after the first message
        first = {"sent": False}

        def before(ns):
            if not first["sent"]:
                first["sent"] = True
                os.kill(os.getpid(), signal.SIGINT)
        replay(self, logs, before=before)

    monkeypatch.setattr(EncodedRun, "replay", ctrl_c_midway)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            mcaplog.write(tmp_path / "whole.mcap", logged.result, scenario_yaml="",
                          model_xml=None, metrics={})
    finally:
        signal.signal(signal.SIGINT, previous)
    assert [p.name for p in tmp_path.iterdir()] == ["whole.mcap"]
    assert mcaplog.read(tmp_path / "whole.mcap").result.steps == logged.result.steps
