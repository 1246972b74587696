"""The ``afsmc`` command line (layer 9, the face): parse, call, print.

``main(argv)`` is the console script; bad input is one line on stderr and exit code 2, Ctrl-C
exit code 130, a closed output pipe (``afsmc laws | head``) a quiet end with exit code 141 (128 +
SIGPIPE, what a shell reports for a Unix tool ended by it). Arguments: ``afsmc.cli.parser``;
commands: ``afsmc.cli.commands``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from afsmc.cli.commands import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_PIPE_CLOSED
from afsmc.cli.parser import build_parser
from afsmc.errors import UserError

__all__ = ["build_parser", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    try:
        try:
            return _main(argv)
        finally:  # (also after --help) a closed pipe shows here, not at the interpreter's exit
            sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (| head): end quietly, as Unix tools do
        _discard_stdout()
        return EXIT_PIPE_CLOSED


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush of what is still
    buffered for the closed pipe does not print an error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # stdout is no file (captured, closed)
        pass


def _main(argv: Sequence[str] | None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except UserError as exc:
        print(f"afsmc: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("afsmc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
