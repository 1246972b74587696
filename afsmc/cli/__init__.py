"""The ``afsmc`` command line (layer 9, the face): parse, call, print.

``main(argv)`` is the console script; bad input is one line on stderr and exit code 2, Ctrl-C
exit code 130. Arguments: ``afsmc.cli.parser``; commands: ``afsmc.cli.commands``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from afsmc.cli.commands import EXIT_BAD_INPUT, EXIT_INTERRUPTED
from afsmc.cli.parser import build_parser
from afsmc.errors import UserError

__all__ = ["build_parser", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except UserError as exc:
        print(f"afsmc: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("afsmc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
