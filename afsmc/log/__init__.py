"""MCAP logs of runs, with Foxglove schemas: ``write(path, result, ...)`` and ``read(path)``.

The topic names and schemas (the log contract) live in ``afsmc.log.contract``.
"""

from contextlib import contextmanager

from afsmc.errors import UserError
from afsmc.log.reader import LogData, read, read_summary
from afsmc.log.writer import write

__all__ = ["LogData", "read", "read_summary", "serve_run", "write"]


@contextmanager
def serve_run(*, live: bool, host: str, port: int, speed: float, hold: bool,
              wait_for_client: bool = False):
    """``afsmc run [--live]``: yields the function that writes the run's log; with ``live``, one
    that also serves it (``afsmc.log.live``, imported only then), stopped on exit. ``hold`` and
    ``wait_for_client`` without ``live`` are a ``UserError``."""
    if not live:
        for flag, given in (("--wait-for-client", wait_for_client), ("--hold", hold)):
            if given:
                raise UserError(f"{flag}: only with --live")
        yield write
        return
    from afsmc.log.live import serve_run as start

    server, publish = start(host=host, port=port, speed=speed, hold=hold,
                            wait_for_client=wait_for_client)
    try:
        yield publish
    finally:
        server.stop()
