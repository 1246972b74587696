"""afsmc: a MuJoCo harness for robust task-space controllers of robot manipulators.

The specification is the paper "Task-space Feedback Control of Robot Manipulator with
Uncertain Jacobian Matrix, Via Robust Adaptive Fuzzy Sliding Mode Control" (see README.md).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("afsmc")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
