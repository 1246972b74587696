"""Layer 7, performance: what a step, a logged run, a batch and a sweep cost (``suite``, behind
``afsmc bench``), the solve_ivp alternatives it is measured against (``ivp``) and the compute
cost of one law call (``cost``).

Imports layers 0-6 (the sweeps, for their throughput); never the paper or the studies.
"""
