"""The registry of control laws: the one list of laws, and the extension point for your own.

``controller.type`` in a scenario names a law in one of three ways, tried in this order:
1. a built-in name (``REGISTRY``; ``ALIASES`` keeps old names working);
2. a name registered by an installed package under the entry-point group ``afsmc.controllers``
   (``[project.entry-points."afsmc.controllers"] my_law = "my_package.laws:MyLaw"``);
3. an import path ``package.module:Class`` of a ``TaskSpaceController`` subclass.
Importing a module runs its top-level code, so (3) is imported only where the caller says the
user chose it (``imports``): ``True`` for a file the user runs (running a file is choosing it), a
set of module names for the modules the user named (``afsmc validate --allow-import MODULE``),
``False`` (the default) for content the user did not write, such as a log's attached scenario.
A refused import path raises ``ImportRefused`` before anything is imported.
``resolve_law`` returns the class; its ``Spec`` declares the law's parameters (units, defaults,
tuning ranges), which the scenario schema validates, and ``from_spec`` builds it.

Every law runs on every arm: its gains are one number or one per task axis of the arm it runs
on (``afsmc.control.spec.Gain``), and the laws of one's own that were written for the paper's
two-link arm (``PosPair`` and ``Matrix2`` gains) run there as before.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from importlib.metadata import entry_points

from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80, linear_prior
from afsmc.control.base import TaskSpaceController
from afsmc.control.classic import OSC, ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

__all__ = ["ALIASES", "ENTRY_POINT_GROUP", "REGISTRY", "ImportRefused", "Imports", "UnknownLaw",
           "linear_prior", "resolve_law"]

ENTRY_POINT_GROUP = "afsmc.controllers"

#: the built-in laws, by the name a scenario file gives
REGISTRY: dict[str, type[TaskSpaceController]] = {
    cls.name: cls
    for cls in (SMC19, SMC36, FSMC, AFSMC61, AFSMC80, Shahnazi, SMCBoundary, ComputedTorque,
                SuperTwisting, OSC)
}

#: names accepted in scenario files for laws that were renamed
ALIASES: dict[str, str] = {"smc": "smc36"}  # SMC (36) was "smc" before it was named beside smc19


class UnknownLaw(LookupError):
    """``controller.type`` names no built-in law, no registered one and no importable class."""

    #: the scenario's field an error message names before the message
    field = "controller"

    def __str__(self) -> str:
        return str(self.args[0])


class ImportRefused(UnknownLaw):
    """``controller.type`` is an import path whose module the user did not choose."""

    def __init__(self, name: str, module: str) -> None:
        super().__init__(f"type {name!r} would import module {module!r}, which runs its code; "
                         f"pass --allow-import {module} to allow it")
        self.module = module


#: which import paths may be imported: True any, False none, else these module names
Imports = bool | Iterable[str]


def _may_import(module: str, imports: Imports) -> bool:
    if isinstance(imports, bool):
        return imports
    return module in ({imports} if isinstance(imports, str) else set(imports))


def _found(name: str, imports: Imports) -> object | None:
    """What a registered name or an import path names (None: neither); an import path is
    imported only when ``imports`` allows its module."""
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == name:
            return ep.load()
    if ":" not in name:
        return None
    module, _, attr = name.partition(":")
    if not (all(part.isidentifier() for part in module.split(".")) and attr.isidentifier()):
        raise UnknownLaw(f"{name!r} is not an import path 'package.module:Class'")
    if not _may_import(module, imports):
        raise ImportRefused(name, module)
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise UnknownLaw(f"cannot import {name!r} ({type(exc).__name__}: {exc})") from None


def _unknown(name: str, builtin: Iterable[str], what: str) -> UnknownLaw:
    known = list(builtin) + sorted(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))
    return UnknownLaw(f"unknown type {name!r} (expected one of {known}, or "
                      f"'package.module:Class' of {what})")


def resolve_law(name: str, *, imports: Imports = False) -> type[TaskSpaceController]:
    """The law class that ``controller.type`` names (see the module docstring); an import path
    is imported only when ``imports`` allows its module, else ``ImportRefused``."""
    name = ALIASES.get(name, name)
    if name in REGISTRY:
        return REGISTRY[name]
    cls = _found(name, imports)
    if cls is None:
        raise _unknown(name, sorted(REGISTRY), "a TaskSpaceController")
    if not (isinstance(cls, type) and issubclass(cls, TaskSpaceController)):
        raise UnknownLaw(f"{name!r} is not a TaskSpaceController subclass")
    return cls
