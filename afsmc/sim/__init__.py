"""Layer 2, the simulation: trajectories, disturbances, payload events, the plants (MuJoCo and
analytic), the runner (the one loop over time), the compiled engine and its batches, and the
record of a run (``RunResult``). Any arm from an MJCF: ``arm_loop`` (the readable loop),
``arm_engine`` (the compiled one), ``arm_members`` (its models, one run or a batch side by
side) and ``arm_compiled`` (its entry points).

Imports layers 0-1 (arm, control); never the scenario object, I/O, matplotlib or the log writer.
"""
