"""Layer 8, the studies that judge the paper's claims: the control period (``dt``), tuning on an
equal budget (``tune``), the effects battery (``battery``), the shared runner (``runner``), the
report (``report``) and ``afsmc study all`` (``suite``).

Imports every layer below: the sweeps run its samples, the paper gives its table, steps and
claims (``afsmc.paper.claims``).
"""
