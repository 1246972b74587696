"""Ctrl-C while a log is being written: finish the file first, then raise.

A KeyboardInterrupt raised at an arbitrary bytecode can land inside a write, inside the
message stream's generator (which ends it, so the rest of the run could not be written) or
inside the rename. Within ``ctrl_c_deferred`` a SIGINT or SIGTERM only sets an event; the
writer reads it between messages and raises KeyboardInterrupt once the file is finalized.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["ctrl_c_deferred"]


@contextlib.contextmanager
def ctrl_c_deferred() -> Iterator[threading.Event]:
    """Within the block SIGINT and SIGTERM set the yielded event instead of raising; the
    handlers in force before are restored on exit. Only the main thread can catch signals:
    elsewhere nothing changes and the event stays clear. A signal ignored before stays ignored."""
    pressed = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield pressed
        return
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is not signal.SIG_IGN:
            previous[sig] = signal.signal(sig, lambda signum, frame: pressed.set())
    try:
        yield pressed
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
