"""Layer 1, the control laws: one module per family, the fuzzy basis, and the registry.

Nothing here imports MuJoCo or does I/O: a law sees the nominal parameters and the measurement.
"""

from afsmc.control.base import ControlOutput, NominalModel, Sliding, TaskSpaceController
from afsmc.control.registry import REGISTRY, linear_prior

__all__ = ["REGISTRY", "ControlOutput", "NominalModel", "Sliding", "TaskSpaceController",
           "linear_prior"]
