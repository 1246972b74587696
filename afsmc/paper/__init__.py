"""Layer 7, the paper reproduction: the paper's own numbers (``results``), its claims as tests
on measured numbers (``claims``, also judged by the studies), running its steps, baselines and
payload experiments (``reproduce``, ``reproduction``), its figures (``figures``) and the report
(``report``, built from ``settings``, ``analysis``, ``tables`` and ``verdicts``).

Imports layers 0-6 and ``afsmc.bench.cost`` (each law's compute cost); never the studies.
"""
