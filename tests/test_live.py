"""afsmc run --live: a Foxglove WebSocket client sees the file's channels and messages."""

from __future__ import annotations

import asyncio
import json
import socket
import struct
import subprocess
import sys
import threading

import pytest
import websockets
from mcap.reader import make_reader

from afsmc.cli import main
from afsmc.log import contract as S
from afsmc.log.live import LiveServer
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.shipped import scenario_path

from .helpers import shipped
from .test_reliability import _default_sigint

SUBPROTOCOL = "foxglove.sdk.v1"  # the only one foxglove-sdk 0.30 accepts
OP_MESSAGE_DATA = 0x01


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def file_messages(path, topic: str) -> list[tuple[int, bytes]]:
    with open(path, "rb") as f:
        return [(m.log_time, bytes(m.data)) for _, _, m in
                make_reader(f).iter_messages(topics=[topic], log_time_order=True)]


async def _collect(url: str, topic: str, *, idle_s: float = 1.5):
    """Connect with the Foxglove subprotocol, wait for the advertisements, subscribe to
    ``topic``, gather (log_time, payload) until the server is idle or closes."""
    async with websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=None,
                                  open_timeout=10) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        channels: dict[str, dict] = {}
        # every channel advertised first: foxglove-sdk 0.30 may refuse a subscription that
        # comes while it is still adding channels (as Foxglove's app, subscribe after them)
        while len(channels) < len(S.TOPICS):
            msg = json.loads(await asyncio.wait_for(ws.recv(), 20))
            if msg["op"] == "advertise":
                channels.update({c["topic"]: c for c in msg["channels"]})
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": 7, "channelId": channels[topic]["id"]}]}))
        got: list[tuple[int, bytes]] = []
        while True:
            try:
                frame = await asyncio.wait_for(ws.recv(), idle_s)
            except (TimeoutError, websockets.ConnectionClosed):
                return channels, got
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c for c in msg["channels"]})
            elif frame[0] == OP_MESSAGE_DATA:
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                assert sub == 7
                got.append((log_time, bytes(frame[13:])))


def _serve_in_thread(server: LiveServer, scn, path, **kwargs):
    held = threading.Event()
    box: dict = {}

    def target():
        box["logged"] = run_and_log(scn, path, write=lambda *a, **k: server.publish_and_write(
            *a, on_hold=held.set, **kwargs, **k))

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    return thread, held, box


def test_a_client_connected_during_the_run_receives_the_files_task_messages_as_they_come(
        tmp_path):
    scn = shipped("paper/step3_2_afsmc80.yaml", duration=1.0)
    server = LiveServer(port=0)
    try:
        thread, _, _ = _serve_in_thread(server, scn, tmp_path / "live.mcap", speed=0.5)
        channels, got = asyncio.run(_collect(server.url, "/task"))
        thread.join(30)
    finally:
        server.stop()
    assert {"/task", "/control", "/joint_states", "/scene", "/tf"} <= set(channels)
    task = channels["/task"]
    assert (task["encoding"], task["schemaName"], task["schemaEncoding"]) == (
        "protobuf", "afsmc.Task", "protobuf")
    in_file = file_messages(tmp_path / "live.mcap", "/task")
    assert len(in_file) == 2001
    # subscribed a moment after the advertisement: the run from then on, byte for byte
    assert len(got) > len(in_file) // 2
    assert got == in_file[-len(got):]


def test_hold_serves_the_whole_run_to_a_client_that_comes_after_it(tmp_path):
    scn = shipped("paper/step3_2_afsmc80.yaml", duration=0.5)
    server = LiveServer(port=0)
    try:
        thread, held, box = _serve_in_thread(server, scn, tmp_path / "held.mcap", speed=50.0,
                                             hold=True)
        assert held.wait(60)
        _, got = asyncio.run(_collect(server.url, "/task"))
    finally:
        server.stop()
    thread.join(30)
    assert box["logged"].result.ok
    assert got == file_messages(tmp_path / "held.mcap", "/task")


def test_live_on_a_port_in_use_is_one_line_and_exit_2_and_writes_nothing(tmp_path, capsys):
    port = free_port()
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", port))
        taken.listen()
        code = main(["run", str(scenario_path("paper/step1_smc.yaml")), "--set",
                     "duration=0.1", "--out", str(tmp_path / "x.mcap"), "--live", "--port",
                     str(port), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and f"127.0.0.1:{port}" in err and "--port" in err
    assert list(tmp_path.iterdir()) == []


def test_a_run_without_live_imports_no_server(tmp_path):
    code = ("import sys; from afsmc.cli import main; "
            f"main(['run', {str(scenario_path('paper/step1_smc.yaml'))!r}, '--set', "
            "'duration=0.01', '--out', sys.argv[1], '--quiet']); "
            "print('afsmc.log.live' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "a.mcap")],
                         capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["False"], out.stderr
    assert (tmp_path / "a.mcap").is_file()


def test_the_live_file_is_the_file_a_plain_run_writes(tmp_path):
    scn = shipped("paper/step1_smc.yaml", duration=0.2)
    plain = run_and_log(scn, tmp_path / "plain.mcap")
    server = LiveServer(port=0)
    try:
        run_and_log(scn, tmp_path / "live.mcap", write=lambda *a, **k: server.publish_and_write(
            *a, speed=100.0, **k))
    finally:
        server.stop()
    for topic in ("/task", "/joint_states", "/scene", "/events"):
        assert file_messages(tmp_path / "live.mcap", topic) == file_messages(plain.path, topic)


def test_ctrl_c_while_serving_exits_130_with_the_whole_run_in_a_finalized_file(tmp_path):
    import signal
    import time

    from afsmc import log as mcaplog

    out = tmp_path / "cut.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "afsmc.cli", "run", str(scenario_path("paper/step1_smc.yaml")),
         "--set", "duration=20", "--out", str(out), "--live", "--port", str(free_port())],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=_default_sigint)
    assert proc.stdout is not None and proc.stdout.readline().startswith("live: ws://")
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".cut.mcap.tmp-*")) and time.monotonic() < deadline:
        time.sleep(0.05)  # publishing has begun once the temporary file is there
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert mcaplog.read(out).result.steps == 40001  # the rest written unpaced
    assert [p.name for p in tmp_path.iterdir()] == ["cut.mcap"]


def test_a_signal_inside_the_flag_block_sets_the_flag_and_raises_nothing():
    import os
    import signal

    from afsmc.log.deferred import ctrl_c_deferred

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with ctrl_c_deferred() as pressed:
            os.kill(os.getpid(), signal.SIGINT)
            assert pressed.wait(5)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, before)


def test_ctrl_c_at_any_moment_of_publishing_leaves_every_message_in_the_file(tmp_path,
                                                                           monkeypatch):
    """Ctrl-C lands at a different point each time (while encoding, in the pacer's sleep, in
    the message stream, in a write); the file must always hold the whole run."""
    import os
    import signal

    import afsmc.log.writer as writer

    scn = shipped("paper/step1_smc.yaml", duration=0.3)
    plain = run_and_log(scn, tmp_path / "plain.mcap")
    encode_run = writer.encode_run
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        for i, delay in enumerate((0.0, 0.013, 0.05, 0.11)):
            server = LiveServer(port=0)
            timer = threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT))

            def encode_then_signal(*args, timer=timer, **kwargs):
                timer.start()  # the delay counts from the start of encoding
                return encode_run(*args, **kwargs)

            monkeypatch.setattr(writer, "encode_run", encode_then_signal)
            try:
                with pytest.raises(KeyboardInterrupt):
                    run_and_log(scn, tmp_path / f"cut{i}.mcap", write=lambda *a, s=server, **k:
                                s.publish_and_write(*a, speed=1.0, **k))
            finally:
                timer.join()
                server.stop()
            for topic in ("/task", "/joint_states", "/scene", "/events"):
                assert file_messages(tmp_path / f"cut{i}.mcap", topic) == \
                    file_messages(plain.path, topic), (delay, topic)
    finally:
        signal.signal(signal.SIGINT, before)
