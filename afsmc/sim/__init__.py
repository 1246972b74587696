"""Layer 2, the simulation: trajectories, disturbances, payload events, the plants (MuJoCo for
the paper's arm and for any arm from an MJCF, and the analytic cross-check), one readable loop
over time (``loop``), one compiled engine (``engine``, on the models of ``members``: one run or
a batch side by side), ``simulate`` (which loop runs a run), ``batch`` (many runs of one arm
together), and the record of a run (``RunResult``). Every arm takes the same path.

Imports layers 0-1 (arm, control); never the scenario object, I/O, matplotlib or the log writer.
"""
