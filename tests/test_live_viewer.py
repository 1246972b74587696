"""afsmc run --live as a viewer sees it: every message stamped with the latest time broadcast.

Foxglove and Lichtblick (``FoxgloveWebSocketPlayer``, ``#getCurrentTime``) give each message
they receive the server's latest broadcast time, never the message's own log_time. The client
here does the same, so a run is drawn right only if it reconstructs every message's log time.
"""

from __future__ import annotations

import asyncio
import json
import struct
import subprocess
import sys
import threading

import pytest
import websockets

from afsmc.log import contract as S
from afsmc.log.live import LiveServer
from afsmc.scenario.shipped import scenario_path

from .helpers import shipped
from .test_live import _serve_in_thread, file_messages, free_port

OP_MESSAGE_DATA, OP_TIME = 0x01, 0x02


async def watch(url: str, *, idle_s: float = 3.0, open_s: float = 120.0,
                subprotocol: str = "foxglove.websocket.v1") -> dict[str, list[tuple[int, bytes]]]:
    """Connect as Lichtblick does, subscribe to every channel once all are advertised, and
    stamp each message with the latest time frame (0 before the first). Returns topic ->
    [(stamp ns, payload)] once the server is idle for ``idle_s`` or closes."""
    got: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in S.TOPICS}
    async with websockets.connect(url, subprotocols=[subprotocol], max_size=None,
                                  open_timeout=10) as ws:
        info = json.loads(await ws.recv())
        assert info["op"] == "serverInfo" and "time" in info["capabilities"]
        channels: dict[str, dict] = {}
        while len(channels) < len(S.TOPICS):
            msg = json.loads(await asyncio.wait_for(ws.recv(), open_s))
            if msg["op"] == "advertise":
                channels.update({c["topic"]: c for c in msg["channels"]})
        topic_of = {100 + c["id"]: topic for topic, c in channels.items()}
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sub, "channelId": sub - 100} for sub in topic_of]}))
        clock = 0
        while True:
            try:
                frame = await asyncio.wait_for(ws.recv(), idle_s)
            except (TimeoutError, websockets.ConnectionClosed):
                return got
            if isinstance(frame, bytes) and frame[0] == OP_TIME:
                (clock,) = struct.unpack_from("<Q", frame, 1)
            elif isinstance(frame, bytes) and frame[0] == OP_MESSAGE_DATA:
                (sub,) = struct.unpack_from("<I", frame, 1)
                got[topic_of[sub]].append((clock, bytes(frame[13:])))


def assert_sees_the_whole_file(got, path) -> None:
    for topic in S.TOPICS:
        in_file = file_messages(path, topic)
        assert in_file, topic
        assert got[topic] == in_file, topic  # every message, once, stamped with its log time


def test_a_viewer_that_waits_from_the_start_stamps_every_message_with_its_log_time(tmp_path):
    scn = shipped("payload_grasp.yaml", duration=0.4,
                  **{"plant.events": [{"t": 0.1, "grasp": {"mass": 2.0, "offset": [0.1, 0.0]}},
                                      {"t": 0.3, "release": True}]})
    server = LiveServer(port=0)
    try:
        thread, _, box = _serve_in_thread(server, scn, tmp_path / "live.mcap", speed=2.0,
                                          wait_for_client=True)
        got = asyncio.run(watch(server.url))
        thread.join(60)
    finally:
        server.stop()
    assert box["logged"].result.ok
    assert_sees_the_whole_file(got, tmp_path / "live.mcap")


def test_late_viewers_each_get_their_own_replay_with_the_live_times(tmp_path):
    scn = shipped("paper/step3_2_afsmc80.yaml", duration=0.5)
    server = LiveServer(port=0)
    try:
        thread, held, box = _serve_in_thread(server, scn, tmp_path / "held.mcap", speed=1.0,
                                             hold=True)
        assert held.wait(120)

        async def two_viewers():
            async def second():
                await asyncio.sleep(0.7)  # joins while the first one's replay runs
                return await watch(server.url)
            return await asyncio.gather(watch(server.url), second())

        first, second = asyncio.run(two_viewers())
    finally:
        server.stop()
    thread.join(30)
    assert box["logged"].result.ok
    assert_sees_the_whole_file(first, tmp_path / "held.mcap")  # not the history twice
    assert_sees_the_whole_file(second, tmp_path / "held.mcap")


def test_a_viewer_subscribing_again_during_a_replay_gets_it_from_the_start(tmp_path):
    """What the viewer does on a new panel: the replay starts over (time goes back: a seek)."""
    scn = shipped("paper/step1_smc.yaml", duration=0.3)
    server = LiveServer(port=0)
    try:
        thread, held, _ = _serve_in_thread(server, scn, tmp_path / "held.mcap", speed=0.5,
                                           hold=True)
        assert held.wait(120)

        async def resubscribe():
            async with websockets.connect(server.url, subprotocols=["foxglove.websocket.v1"],
                                          max_size=None) as ws:
                channels = {}
                while len(channels) < len(S.TOPICS):
                    msg = json.loads(await ws.recv())
                    channels.update({c["topic"]: c["id"] for c in msg.get("channels", ())})
                await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                    {"id": 1, "channelId": channels["/task"]}]}))
                times = []
                while len(times) < 200:
                    frame = await asyncio.wait_for(ws.recv(), 10)
                    if frame[0] == OP_TIME:
                        times.append(struct.unpack_from("<Q", frame, 1)[0])
                await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                    {"id": 2, "channelId": channels["/control"]}]}))
                while True:
                    frame = await asyncio.wait_for(ws.recv(), 10)
                    if frame[0] == OP_TIME:
                        times.append(struct.unpack_from("<Q", frame, 1)[0])
                        if len(times) > 201 and times[-1] < times[-2]:
                            return times
        times = asyncio.run(resubscribe())
    finally:
        server.stop()
    thread.join(30)
    end = 300_000_000  # a replay opens at the run's end, then goes back: a seek
    assert times[:4] == [end, 0, 500_000, 1_000_000] and times[-2:] == [end, 0]


def test_run_live_wait_for_client_publishes_the_whole_run_to_the_first_viewer(tmp_path):
    out, port = tmp_path / "cli.mcap", free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "afsmc.cli", "run", str(scenario_path("paper/step1_smc.yaml")),
         "--set", "duration=0.3", "--out", str(out), "--live", "--port", str(port),
         "--wait-for-client", "--speed", "2", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().startswith(f"live: ws://127.0.0.1:{port}")
        waiting = threading.Event()
        threading.Thread(target=lambda: (proc.stdout.readline(), waiting.set()),
                         daemon=True).start()
        got = asyncio.run(watch(f"ws://127.0.0.1:{port}", subprotocol="foxglove.sdk.v1"))
        assert waiting.is_set()  # it said it was waiting before it published
        assert proc.wait(60) == 0, proc.stderr.read() if proc.stderr else ""
    finally:
        proc.kill()
    assert_sees_the_whole_file(got, out)


@pytest.mark.parametrize("flag", ["--hold", "--wait-for-client"])
def test_a_live_flag_without_live_is_one_line_and_exit_2(tmp_path, capsys, flag):
    from afsmc.cli import main

    code = main(["run", str(scenario_path("paper/step1_smc.yaml")), "--set", "duration=0.1",
                 "--out", str(tmp_path / "x.mcap"), flag, "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and flag in err and "--live" in err
    assert list(tmp_path.iterdir()) == []
