"""The registry of control laws: the name a scenario file gives (``controller.type``) -> class.

It is the one list of laws; the scenario schema, the docs and the studies read it from here.
"""

from __future__ import annotations

from afsmc.control.adaptive_fuzzy import AFSMC61, AFSMC80, linear_prior
from afsmc.control.base import TaskSpaceController
from afsmc.control.classic import ComputedTorque, SuperTwisting
from afsmc.control.fsmc import FSMC
from afsmc.control.shahnazi import Shahnazi
from afsmc.control.smc import SMC19, SMC36, SMCBoundary

__all__ = ["REGISTRY", "linear_prior"]

REGISTRY: dict[str, type[TaskSpaceController]] = {
    cls.name: cls
    for cls in (SMC19, SMC36, FSMC, AFSMC61, AFSMC80, Shahnazi, SMCBoundary, ComputedTorque,
                SuperTwisting)
}
