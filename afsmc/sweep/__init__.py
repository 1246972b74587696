"""Layer 6, sweeps: the sweep file and its samples (``file``), running them serially, in
batches or on Dask workers (``execute``), and their CSV, summary and plots (``output``).

Imports layers 0-5 (``afsmc.view`` for plots); never the benchmarks, the paper or the studies.
"""
