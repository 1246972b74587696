"""The Foxglove WebSocket protocol for one recorded run: each client has its own ordered stream.

Foxglove and Lichtblick stamp every message they receive over a WebSocket with the latest time
the server has broadcast (the message's own log_time is never used). So, to each client, the log
time of every step goes out as a time frame (op 0x02) before that step's messages (op 0x01), in
one ordered stream per client. foxglove-sdk's server (0.30) cannot keep that order: it queues
time broadcasts and messages on two queues per client, which its sender reads in random order
(``tokio::select!`` in ``connected_client/poller.rs``), and it has one sink for all clients, so a
replay for a late client went to every client.

``StreamServer`` serves the list of (log_time ns, topic, bytes) of a run: ``release(n)`` lets the
clients have its first ``n`` messages (the live run, paced by the caller); a client that connects
then starts where the run is. After ``hold(speed)`` a client that connects gets its own replay
of the whole run from t = 0, with the same time frames, paced at ``speed`` x real time; it
starts once the client's subscriptions have settled (``SETTLE_S``) and starts over when the
client subscribes to another channel later (the viewer sees time go back, a seek, and redraws).
A replay opens with one time frame at the run's end: Lichtblick forgets its time when it
reconnects but keeps what it drew, and this makes the replay a seek that clears it. No
keepalive pings: a viewer that lags behind the stream reads a ping only after the data before it,
and websockets' 20 s timeout dropped such a viewer (which then reconnected and drew the run
twice).
The server runs on its own thread and event loop (``websockets``); every method here is called
from other threads.
"""

from __future__ import annotations

import asyncio
import base64
import bisect
import contextlib
import json
import struct
import threading
import time
import uuid
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.exceptions import ConnectionClosed
from websockets.typing import Subprotocol

from afsmc.log.encode import ChannelSpec

__all__ = ["OP_MESSAGE_DATA", "OP_TIME", "SETTLE_S", "SUBPROTOCOLS", "StreamServer"]

#: Lichtblick offers both; the Foxglove app and foxglove-sdk's clients offer the second
SUBPROTOCOLS = (Subprotocol("foxglove.websocket.v1"), Subprotocol("foxglove.sdk.v1"))
OP_MESSAGE_DATA, OP_TIME = 0x01, 0x02
SETTLE_S = 0.5  # a replay (and --wait-for-client) starts this long after the last subscription
_CHUNK = 256  # frames sent before the event loop serves the other clients


@dataclass(eq=False)
class _Client:
    ws: ServerConnection
    replay: bool  # connected after the run: its own replay from t = 0
    cursor: int = 0  # index of the next message of the run to consider
    last_ns: int | None = None  # the last time frame sent
    subs: dict[int, int] = field(default_factory=dict)  # channel id -> subscription id
    start_at: float | None = None  # replay: loop time of t = 0 (None: not yet subscribed)
    wake: asyncio.Event = field(default_factory=asyncio.Event)


class StreamServer:
    """A Foxglove WebSocket server on ``host:port`` (port 0: any free one) with the ``time``
    capability. Raises ``OSError`` when it cannot bind."""

    def __init__(self, host: str, port: int, *, name: str = "afsmc") -> None:
        self.name, self.session = name, uuid.uuid4().hex
        self._channels: list[dict[str, Any]] = []
        self._topic_ids: dict[str, int] = {}
        self._messages: list[tuple[int, int, bytes]] = []  # (ns, channel id, bytes)
        self._ns: list[int] = []
        self._released = 0
        self._speed: float | None = None  # set by hold(): clients after that get a replay
        self._clients: set[_Client] = set()
        self._last_subscribe: float | None = None  # time.monotonic() of the last live one
        self._notify_pending = False
        self._loop = asyncio.new_event_loop()
        self._server: Server | None = None
        bound: asyncio.Future[int] = self._loop.create_future()
        self._thread = threading.Thread(target=self._run, args=(host, port, bound), daemon=True,
                                        name="afsmc-live")
        self._thread.start()
        self.port = asyncio.run_coroutine_threadsafe(self._result(bound), self._loop).result()

    # ---- called from other threads ------------------------------------------------------------
    def set_run(self, channels: Sequence[ChannelSpec],
                messages: Sequence[tuple[int, str, bytes]]) -> None:
        """Advertise ``channels`` (to the clients connected now and later) and take the run's
        messages, in log-time order; none is released yet."""
        ids = {spec.topic: i + 1 for i, spec in enumerate(channels)}
        adverts = [{"id": ids[s.topic], "topic": s.topic, "encoding": s.message_encoding,
                    "schemaName": s.schema_name, "schemaEncoding": s.schema_encoding,
                    "schema": base64.b64encode(s.schema).decode()} for s in channels]
        msgs = [(ns, ids[topic], data) for ns, topic, data in messages]
        self._call(self._set_run(adverts, ids, msgs))

    def release(self, count: int) -> None:
        """Clients of the live run may have the first ``count`` messages."""
        self._released = count
        if not self._notify_pending:
            self._notify_pending = True
            self._loop.call_soon_threadsafe(self._wake_all)

    def hold(self, speed: float) -> None:
        """The run is over: a client that connects from now on gets its own replay."""
        self._loop.call_soon_threadsafe(setattr, self, "_speed", speed)

    def subscribed_since(self) -> float | None:
        """time.monotonic() of the last subscription of a live client (None: none yet)."""
        return self._last_subscribe

    def drain(self, timeout: float) -> bool:
        """Wait (at most ``timeout`` s) until every live client has been sent every released
        message: a viewer that lags behind gets the whole run before the server stops."""
        deadline = time.monotonic() + timeout
        while not self._call(self._drained()):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.05)
        return True

    def stop(self) -> None:
        if self._thread.is_alive():
            self._call(self._close())
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(10)

    def _call(self, coro) -> Any:
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(30)

    # ---- the server's thread --------------------------------------------------------------
    def _run(self, host: str, port: int, bound: asyncio.Future[int]) -> None:
        asyncio.set_event_loop(self._loop)
        self._loop.create_task(self._bind(host, port, bound))
        self._loop.run_forever()
        tasks = asyncio.all_tasks(self._loop)
        for task in tasks:
            task.cancel()
        self._loop.run_until_complete(asyncio.gather(*tasks, return_exceptions=True))
        self._loop.close()

    async def _bind(self, host: str, port: int, bound: asyncio.Future[int]) -> None:
        try:
            self._server = await serve(self._handler, host, port, subprotocols=SUBPROTOCOLS,
                                       compression=None, max_size=1 << 20,
                                       write_limit=1 << 20, ping_interval=None)
        except OSError as exc:
            bound.set_exception(exc)
            return
        bound.set_result(int(self._server.sockets[0].getsockname()[1]))

    @staticmethod
    async def _result(bound: asyncio.Future[int]) -> int:
        return await bound

    async def _close(self) -> None:
        if self._server is not None:
            self._server.close()
            await self._server.wait_closed()

    async def _set_run(self, adverts: list[dict[str, Any]], ids: dict[str, int],
                       msgs: list[tuple[int, int, bytes]]) -> None:
        self._channels, self._topic_ids, self._messages = adverts, ids, msgs
        self._ns = [m[0] for m in msgs]
        for c in list(self._clients):
            await self._advertise(c)

    async def _drained(self) -> bool:
        return all(c.replay or c.cursor >= self._released for c in self._clients)

    async def _advertise(self, c: _Client) -> None:
        if self._channels:
            await c.ws.send(json.dumps({"op": "advertise", "channels": self._channels}))

    def _wake_all(self) -> None:
        self._notify_pending = False
        for c in self._clients:
            c.wake.set()

    async def _handler(self, ws: ServerConnection) -> None:
        c = _Client(ws, replay=self._speed is not None, cursor=self._released)
        if c.replay:
            c.cursor = 0
        try:
            await ws.send(json.dumps({
                "op": "serverInfo", "name": self.name, "capabilities": ["time"],
                "supportedEncodings": ["protobuf"], "metadata": {}, "sessionId": self.session}))
            await self._advertise(c)
            self._clients.add(c)
            pump = asyncio.create_task(self._pump(c))
            try:
                async for text in ws:
                    if isinstance(text, str):
                        self._on_request(c, json.loads(text))
            finally:
                pump.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await pump
        except (ConnectionClosed, ValueError, KeyError, TypeError, AttributeError):
            pass  # a client gone, or one that speaks another protocol: drop it
        finally:
            self._clients.discard(c)

    def _on_request(self, c: _Client, msg: dict[str, Any]) -> None:
        op = msg.get("op")
        if op == "subscribe":
            known = {ch["id"] for ch in self._channels}
            new = {s["channelId"]: s["id"] for s in msg.get("subscriptions", ())
                   if s.get("channelId") in known}
            c.subs.update(new)
            if new and c.replay:  # (re)start the replay once the subscriptions settle
                c.cursor, c.last_ns = 0, None
                c.start_at = self._loop.time() + SETTLE_S
            elif new:
                self._last_subscribe = time.monotonic()
        elif op == "unsubscribe":
            gone = set(msg.get("subscriptionIds", ()))
            c.subs = {ch: sub for ch, sub in c.subs.items() if sub not in gone}
        c.wake.set()

    def _limit(self, c: _Client) -> tuple[int, float | None]:
        """(messages the client may have now, seconds until it may have more or None)."""
        if not c.replay:
            return self._released, None
        if c.start_at is None or self._speed is None:
            return 0, None
        elapsed = self._loop.time() - c.start_at
        if elapsed < 0:
            return 0, -elapsed
        if self._speed <= 0 or self._speed == float("inf"):
            return len(self._ns), None
        limit = bisect.bisect_right(self._ns, int(elapsed * self._speed * 1e9))
        wait = (None if limit >= len(self._ns)
                else self._ns[limit] * 1e-9 / self._speed - elapsed)
        return limit, wait

    async def _pump(self, c: _Client) -> None:
        """Send the client its stream: before each new log time a time frame, then the messages
        of its subscribed channels."""
        try:
            while True:
                limit, wait = self._limit(c)
                if c.cursor >= limit:
                    c.wake.clear()
                    with contextlib.suppress(TimeoutError):
                        await asyncio.wait_for(c.wake.wait(), wait)
                    continue
                start = c.start_at
                if c.replay and c.cursor == 0 and c.last_ns is None and self._ns:
                    # the run's end first: a viewer that reconnects (it keeps what it drew and
                    # forgets its time) sees time go back, a seek, and clears before the replay
                    c.last_ns = self._ns[-1]
                    await c.ws.send(struct.pack("<BQ", OP_TIME, c.last_ns))
                for ns, channel, data in self._messages[c.cursor: min(limit, c.cursor + _CHUNK)]:
                    if ns != c.last_ns:
                        await c.ws.send(struct.pack("<BQ", OP_TIME, ns))
                        c.last_ns = ns
                    sub = c.subs.get(channel)
                    if sub is not None:
                        await c.ws.send(struct.pack("<BIQ", OP_MESSAGE_DATA, sub, ns) + data)
                    if c.start_at != start:
                        break  # the replay started over
                    c.cursor += 1
                await asyncio.sleep(0)
        except ConnectionClosed:
            pass
