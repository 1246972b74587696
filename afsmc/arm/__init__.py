"""Layer 0, what an arm is: its parameters (``params``: Table 1, the true and the nominal
arm), the MJCF model built from them (``mjcf``), and the paper's two-link closed forms: tip
kinematics (``kinematics``), M, V, G and the task-space transform (``dynamics``), the tip-frame
closed forms (82)-(90) (``closed_forms``).

Imports numpy and mujoco only. The two-link closed forms are one arm's model: an arm read from
any MJCF file (its joints, tool, true and nominal versions) joins them here as modules of its
own, and the controller's model of such an arm comes from MuJoCo on its nominal MJCF.
"""
