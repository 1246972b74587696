"""Typed errors that the command line turns into one line and exit code 2."""

from __future__ import annotations

__all__ = ["UserError"]


class UserError(Exception):
    """Bad input from the user: a scenario, sweep file, log, path or option.

    The message is one line that names the file and the field, e.g.
    ``step2.yaml: nominal.m1: must be > 0``.
    """
