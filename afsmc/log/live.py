"""A run served live over foxglove-sdk's WebSocket server while its MCAP log is written.

The run is simulated first (several times faster than real time), encoded once, then its
messages are published in log-time order, paced at real time x ``speed``, to the server and to
the file alike: a client sees the file's channels, schemas and bytes. Foxglove's "Open
connection" (``ws://HOST:PORT``) shows the arm moving and the plots growing.

Two foxglove Contexts keep the sinks apart (one holds the file, one the server), so a replay
for a late client never reaches the file. The server starts before anything is simulated or
written: a port in use is a ``UserError`` and no file appears. Ctrl-C (or SIGTERM) stops the
pacing; the rest of the run is written to the file unpaced and the file is finalized (exit 130
upstream). While encoding and publishing, the signal only sets a flag that the loop reads
between messages (``afsmc.log.deferred``, through ``afsmc.log.writer.write``).
``hold``: after the run the server stays up, and a client subscribing to a channel gets that
channel's whole run (a replay goes to every subscriber of the channel: foxglove-sdk 0.30 has no
per-client sink, so a second late client makes the first see the history twice).
"""

from __future__ import annotations

import math
import queue
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from foxglove.websocket import Capability, ServerListener

import foxglove
from afsmc.arm.params import ArmParams, Payload
from afsmc.errors import UserError
from afsmc.log.encode import EncodedRun, LogFn
from afsmc.log.writer import open_channels, write
from afsmc.sim.result import RunResult

__all__ = ["LiveServer", "Pacer", "serve_run"]

_TIME_HZ = 30.0  # how often the server broadcasts the simulation time


class Pacer:
    """Sleeps until the wall clock reaches log time ``ns`` / ``speed`` (from the first call);
    ``speed`` inf or <= 0: no pacing. ``stop``: an event that ends a sleep early."""

    def __init__(self, speed: float, stop: threading.Event | None = None) -> None:
        self.speed = speed
        self.stop = stop or threading.Event()
        self.t0: float | None = None

    def wait(self, ns: int) -> None:
        if self.speed <= 0 or math.isinf(self.speed):
            return
        now = time.perf_counter()
        if self.t0 is None:
            self.t0 = now - ns * 1e-9 / self.speed
        delay = self.t0 + ns * 1e-9 / self.speed - now
        if delay > 0:
            self.stop.wait(delay)


class _Replay(ServerListener):
    """In the hold phase, a subscription queues its channel; a worker thread re-logs that
    channel's messages (never in the callback: it runs on the server's thread)."""

    def __init__(self) -> None:
        self.encoded: EncodedRun | None = None
        self.logs: dict[str, Callable[[bytes, int], None]] = {}
        self.enabled = threading.Event()
        self.jobs: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._work, daemon=True, name="afsmc-replay").start()

    def on_subscribe(self, client, channel) -> None:
        if self.enabled.is_set():
            self.jobs.put(channel.topic)

    def on_unsubscribe(self, client, channel) -> None:
        pass

    def _work(self) -> None:
        while True:
            topic = self.jobs.get()
            if self.encoded is None or topic not in self.logs:
                continue
            log = self.logs[topic]
            for i, (ns, t, data) in enumerate(self.encoded.in_time_order()):
                if t == topic:
                    log(data, ns)
                if i % 2000 == 1999:
                    time.sleep(0.002)  # let the per-client queues drain


class LiveServer:
    """foxglove-sdk's WebSocket server on ``host:port`` (port 0: any free one). Raises
    ``UserError`` when the port is in use."""

    def __init__(self, *, host: str = "127.0.0.1", port: int = 8765, backlog: int = 1 << 20):
        self.host = host
        self.context = foxglove.Context()
        self.listener = _Replay()
        try:
            self.server = foxglove.start_server(
                name="afsmc", host=host, port=port, context=self.context,
                server_listener=self.listener, capabilities=[Capability.Time],
                supported_encodings=["protobuf"], message_backlog_size=backlog)
        except RuntimeError as exc:  # "FoxgloveError: Failed to bind port: Address in use"
            reason = str(exc).split(": ")[-1] if "bind" in str(exc) else str(exc)
            raise UserError(f"--live: cannot serve on {host}:{port} ({reason}); "
                            "try another --port") from None
        self.port = int(self.server.port)
        self._stopped = threading.Event()

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def publish_and_write(self, path: Path | str, result: RunResult, *, scenario_yaml: str,
                          model_xml: str | None, metrics: Mapping[str, float], every: int = 1,
                          viewer_rate: float = 50.0, versions: Mapping[str, str] | None = None,
                          arm: ArmParams | None = None, payload0: Payload | None = None,
                          speed: float = 1.0,
                          hold: bool = False, on_hold: Callable[[], None] | None = None,
                          ) -> Path:
        """Publish ``result`` paced at real time x ``speed`` while writing its log to ``path``
        (the same messages); ``hold``: then keep serving until Ctrl-C. Returns the log path;
        Ctrl-C while publishing finishes the file and raises KeyboardInterrupt."""
        def send(encoded: EncodedRun, to_file: dict[str, LogFn],
                 pressed: threading.Event) -> None:
            live = open_channels(encoded.channels, self.context)  # open until the server stops
            self.listener.encoded, self.listener.logs = encoded, live
            messages = encoded.in_time_order()
            pacer, next_time = Pacer(speed, pressed), 0
            for ns, topic, data in messages:
                pacer.wait(ns)
                to_file[topic](data, ns)
                if pressed.is_set():
                    break  # the rest goes to the file only, unpaced
                live[topic](data, ns)
                if ns >= next_time:
                    self.server.broadcast_time(ns)
                    next_time = ns + int(1e9 / _TIME_HZ)
            for ns, topic, data in messages:
                to_file[topic](data, ns)

        written = write(path, result, scenario_yaml=scenario_yaml, model_xml=model_xml,
                        metrics=metrics, every=every, viewer_rate=viewer_rate,
                        versions=versions, arm=arm, payload0=payload0, send=send)
        if hold:
            self.listener.enabled.set()
            if on_hold is not None:
                on_hold()
            try:
                while not self._stopped.wait(0.2):
                    pass
            except KeyboardInterrupt:
                pass
        return written

    def stop(self) -> None:
        """Stop serving (also ends a hold)."""
        if not self._stopped.is_set():
            self._stopped.set()
            self.server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def serve_run(*, host: str, port: int, speed: float, hold: bool):
    """``afsmc run --live``: start the server (a port in use fails now, before the run), print
    its address; returns it and the writer that publishes the run while writing the log."""
    import functools

    if not speed > 0:
        raise UserError("--speed: must be > 0")
    server = LiveServer(host=host, port=port)
    print(f"live: {server.url} (Foxglove: Open connection; {speed:g}x real time)", flush=True)
    on_hold = functools.partial(print, f"live: run served; holding {server.url} "
                                "(Ctrl-C to stop)", flush=True)
    return server, functools.partial(server.publish_and_write, speed=speed, hold=hold,
                                     on_hold=on_hold)
