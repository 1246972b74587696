"""YAML read as a Python user writes numbers: every float literal is a float.

PyYAML follows YAML 1.1, whose floats need a dot and a signed exponent: ``1e-6``, ``1E3`` and
``1.0e6`` are strings there, and a scenario's ``dt: 1e-6`` was refused as "must be a valid
number". ``load_yaml`` reads every Python float literal (``1e-6``, ``1E3``, ``.5``, ``5.``,
``1_000.5``, with a sign) as a float; ``dump_yaml`` quotes a string that would read back as one,
so what it writes reads back as it was. Otherwise both are PyYAML's safe loader and dumper.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

__all__ = ["FLOAT_LITERAL", "dump_yaml", "load_yaml"]

_DIGITS = r"[0-9](?:_?[0-9])*"
#: a Python float literal with an optional sign, but no inf or nan (YAML's ``.inf`` stays)
FLOAT_LITERAL = re.compile(
    rf"^[-+]?(?:(?:(?:{_DIGITS})?\.{_DIGITS}|{_DIGITS}\.)(?:[eE][-+]?{_DIGITS})?"
    rf"|{_DIGITS}[eE][-+]?{_DIGITS})$")
_FIRST = list("-+.0123456789")
_FLOAT_TAG = "tag:yaml.org,2002:float"


class _Loader(yaml.SafeLoader):
    """The safe loader, with Python's float literals."""


class _Dumper(yaml.SafeDumper):
    """The safe dumper, quoting strings that ``_Loader`` would read as floats."""


_Loader.add_implicit_resolver(_FLOAT_TAG, FLOAT_LITERAL, _FIRST)
_Dumper.add_implicit_resolver(_FLOAT_TAG, FLOAT_LITERAL, _FIRST)


def load_yaml(text: str | bytes) -> Any:
    """``yaml.safe_load`` with Python's float literals; raises ``yaml.YAMLError``."""
    return yaml.load(text, Loader=_Loader)  # _Loader is a SafeLoader: no Python objects


def dump_yaml(data: Any, **options: Any) -> str:
    """``yaml.safe_dump``, with strings that look like floats quoted."""
    return yaml.dump(data, Dumper=_Dumper, **options)
