"""Layer 2, the simulation: trajectories, disturbances, payload events, the plants (MuJoCo for
the paper's arm and for any arm from an MJCF, and the analytic cross-check), the one readable
loop over time (``loop``, every arm), the compiled engines and their batches, and the record of
a run (``RunResult``). The paper's arm: ``simulate`` (which loop), ``engine``, ``batch``; any arm
from an MJCF: ``arm_engine`` (the compiled loop), ``arm_members`` (its models, one run or a
batch side by side) and ``arm_compiled`` (its entry points).

Imports layers 0-1 (arm, control); never the scenario object, I/O, matplotlib or the log writer.
"""
