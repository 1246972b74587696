"""Layer 7, the paper reproduction: the paper's own numbers (``results``), what it leaves open
(``choices``: each open choice's reading, range and reasons), running its steps, baselines and
payload experiments (``reproduce``, ``reproduction``), its figures (``figures``), its claims as
tests on measured numbers (``claims``, also judged by the studies) and the report (``report``,
built from ``settings``, ``analysis``, ``tables`` and ``verdicts``).

Imports layers 0-6 and ``afsmc.bench.cost`` (each law's compute cost); never the studies.
"""
