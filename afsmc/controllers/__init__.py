"""Task-space controllers, one module per family, and the registry of their names.

``REGISTRY`` maps the name used in scenario files (``controller.type``) to the class.
"""

from __future__ import annotations

from afsmc.controllers.afsmc import AFSMC61, AFSMC80, linear_prior
from afsmc.controllers.base import ControlOutput, NominalModel, Sliding, TaskSpaceController
from afsmc.controllers.classic import ComputedTorque, SuperTwisting
from afsmc.controllers.fsmc import FSMC
from afsmc.controllers.shahnazi import Shahnazi
from afsmc.controllers.smc import SMC19, SMC36, SMCBoundary

__all__ = [
    "REGISTRY",
    "TaskSpaceController",
    "ControlOutput",
    "NominalModel",
    "Sliding",
    "linear_prior",
    *[
        c.__name__
        for c in (
            AFSMC61,
            AFSMC80,
            ComputedTorque,
            SuperTwisting,
            FSMC,
            Shahnazi,
            SMC19,
            SMC36,
            SMCBoundary,
        )
    ],
]

REGISTRY: dict[str, type[TaskSpaceController]] = {
    cls.name: cls
    for cls in (
        SMC19,
        SMC36,
        FSMC,
        AFSMC61,
        AFSMC80,
        Shahnazi,
        SMCBoundary,
        ComputedTorque,
        SuperTwisting,
    )
}
