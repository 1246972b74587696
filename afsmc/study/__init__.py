"""Layer 8, the studies that judge the paper's claims: the control period (``dt``), tuning on an
equal budget (``tune``), the effects battery (``battery``), the shared runner (``runner``), a
law of one's own against the paper's (``versus``), the search for a reading of the paper's open
choices that reproduces its table (``match``, its report section ``match_report``), the report
(``report``) and ``afsmc study`` (``suite``).

Imports every layer below: the sweeps run its samples, the paper gives its table, steps,
claims (``afsmc.paper.claims``) and open choices (``afsmc.paper.choices``).
"""
