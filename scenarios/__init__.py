"""Scenario files shipped with afsmc (installed as the package ``afsmc._scenarios``)."""
