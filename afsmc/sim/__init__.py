"""Layer 2, the simulation: trajectories, disturbances, payload events, the plants (MuJoCo and
analytic), the runner (the one loop over time), the compiled engine and its batches, and the
record of a run (``RunResult``).

Imports layers 0-1 (arm, control); never the scenario object, I/O, matplotlib or the log writer.
"""
