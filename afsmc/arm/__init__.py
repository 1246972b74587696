"""Layer 0, what an arm is: its parameters (``params``: Table 1, the true and the nominal
arm), the MJCF model built from them (``mjcf``), and the paper's two-link closed forms: tip
kinematics (``kinematics``), M, V, G and the task-space transform (``dynamics``), the tip-frame
closed forms (82)-(90) (``closed_forms``).

Any arm: ``chain`` reads a serial chain of motor-driven joints from an MJCF file (a shipped
arm or the user's) and refuses what cannot be driven; ``estimate`` builds its true model (with
a payload at the tool) and its nominal, mis-estimated one. The controller's model of such an arm
comes from MuJoCo on that nominal MJCF (``task_model``); ``task_kernels`` is its task-space
algebra for compiled loops.

Imports numpy, numba and mujoco only.
"""
