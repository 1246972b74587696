"""Layer 1, the control laws: one module per family, the fuzzy basis, and the registry.

Nothing here does I/O: a law sees its nominal model source (``afsmc.arm.task_model``) and the
measurement, never the true arm. One class per law, the same on every arm.
"""

from afsmc.control.base import ControlOutput, NominalModel, Sliding, TaskSpaceController
from afsmc.control.registry import REGISTRY, linear_prior

__all__ = ["REGISTRY", "ControlOutput", "NominalModel", "Sliding", "TaskSpaceController",
           "linear_prior"]
