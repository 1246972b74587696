"""Layer 5, what a person looks at: figures (``plots``), Foxglove layouts (``layouts``), the
arm's animation (``animate``) and the comparison of logs (``compare``).

Imports layers 0-4 (arm, control, sim, scenario, log, check) and ``afsmc.metrics``; never the
sweeps, the benchmarks, the paper or the studies, which draw with it.
"""
