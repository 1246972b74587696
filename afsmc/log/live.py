"""A run served live to Foxglove over WebSocket while its MCAP log is written.

The run is simulated first (several times faster than real time), encoded once, then its
messages are published in log-time order, paced at real time x ``speed``, to the server and to
the file alike: a client sees the file's channels, schemas and bytes, each step's messages after
a time broadcast of that step's log time (``afsmc.log.stream_server``), which is how Foxglove
and Lichtblick stamp them. Foxglove's "Open connection" (``ws://HOST:PORT``) shows the arm moving
and the plots growing.

The server starts before anything is simulated or written: a port in use is a ``UserError`` and
no file appears. ``wait_for_client``: the publishing starts once a client has subscribed (and
its subscriptions have settled), so a viewer opened before sees the run from t = 0. Ctrl-C (or
SIGTERM) stops the pacing; the rest of the run is written to the file unpaced and the file is
finalized (exit 130 upstream). At the end of a run the server stops once every client has been
sent all of it (a viewer may lag behind the stream). While encoding and publishing, the signal
only sets a flag that the loop reads between messages (``afsmc.log.deferred``, through
``afsmc.log.writer.write``). ``hold``: after the run the server stays up, and each client that
connects gets its own replay of the whole run, the messages and time broadcasts a client
connected from the start got, paced at the same ``speed``.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from afsmc.errors import UserError
from afsmc.log.encode import EncodedRun, LogFn
from afsmc.log.stream_server import SETTLE_S, StreamServer
from afsmc.log.writer import write
from afsmc.sim.result import RunResult

__all__ = ["LiveServer", "Pacer", "serve_run"]

_DRAIN_S = 60.0  # after the run, how long a viewer that lags behind may take to get the rest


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


class LiveServer:
    """The WebSocket server on ``host:port`` (port 0: any free one). Raises ``UserError`` when
    the port is in use."""

    def __init__(self, *, host: str = "127.0.0.1", port: int = 8765) -> None:
        self.host = host
        try:
            self.server = StreamServer(host, port)
        except OSError as exc:  # [Errno 98] address already in use
            raise UserError(f"--live: cannot serve on {host}:{port} ({exc.strerror or exc}); "
                            "try another --port") from None
        self.port = self.server.port
        self._stopped = threading.Event()

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def publish_and_write(self, path: Path | str, result: RunResult, *, scenario_yaml: str,
                          model_xml: str | None, metrics: Mapping[str, float], every: int = 1,
                          viewer_rate: float = 50.0, versions: Mapping[str, str] | None = None,
                          speed: float = 1.0, wait_for_client: bool = False,
                          on_wait: Callable[[], None] | None = None,
                          hold: bool = False, on_hold: Callable[[], None] | None = None,
                          ) -> Path:
        """Publish ``result`` paced at real time x ``speed`` while writing its log to ``path``
        (the same messages); ``wait_for_client``: once a client has subscribed; ``hold``: then
        keep serving until Ctrl-C (or ``stop``). Returns the log path; Ctrl-C while publishing
        finishes the file and raises KeyboardInterrupt."""
        def send(encoded: EncodedRun, to_file: dict[str, LogFn],
                 pressed: threading.Event) -> None:
            messages = list(encoded.in_time_order())
            self.server.set_run(encoded.channels, messages)
            if wait_for_client:
                if on_wait is not None:
                    on_wait()
                self._wait_for_subscriber(pressed)
            pacer, previous, sent = Pacer(speed, pressed), None, 0
            for ns, topic, data in messages:
                if ns != previous:  # a new step: the ones before it go out
                    self.server.release(sent)
                    pacer.wait(ns)
                    previous = ns
                if pressed.is_set():
                    break  # the rest goes to the file only, unpaced
                to_file[topic](data, ns)
                sent += 1
            self.server.release(sent)
            for ns, topic, data in messages[sent:]:
                to_file[topic](data, ns)

        written = write(path, result, scenario_yaml=scenario_yaml, model_xml=model_xml,
                        metrics=metrics, every=every, viewer_rate=viewer_rate,
                        versions=versions, send=send)
        if not hold:
            self.server.drain(_DRAIN_S)
        else:
            self.server.hold(speed)
            if on_hold is not None:
                on_hold()
            try:
                while not self._stopped.wait(0.2):
                    pass
            except KeyboardInterrupt:
                pass
        return written

    def _wait_for_subscriber(self, pressed: threading.Event) -> None:
        """Until a client has subscribed and no subscription came for ``SETTLE_S``, or Ctrl-C."""
        while not pressed.is_set():
            since = self.server.subscribed_since()
            if since is not None and time.monotonic() - since >= SETTLE_S:
                return
            pressed.wait(0.05)

    def stop(self) -> None:
        """Stop serving (also ends a hold)."""
        if not self._stopped.is_set():
            self._stopped.set()
            self.server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def serve_run(*, host: str, port: int, speed: float, hold: bool,
              wait_for_client: bool = False):
    """``afsmc run --live``: start the server (a port in use fails now, before the run), print
    its address; returns it and the writer that publishes the run while writing the log."""
    import functools

    if not speed > 0:
        raise UserError("--speed: must be > 0")
    server = LiveServer(host=host, port=port)
    print(f"live: {server.url} (Foxglove: Open connection; {speed:g}x real time)", flush=True)
    on_wait = functools.partial(print, f"live: waiting for a client to subscribe on "
                                f"{server.url}", flush=True)
    on_hold = functools.partial(print, f"live: run served; holding {server.url}: a client that "
                                "connects now gets the whole run (Ctrl-C to stop)", flush=True)
    return server, functools.partial(server.publish_and_write, speed=speed,
                                     wait_for_client=wait_for_client, on_wait=on_wait,
                                     hold=hold, on_hold=on_hold)
