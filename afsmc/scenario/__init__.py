"""Layer 3, scenarios: the schema, reading files and ``--set``, the shipped files and the table
of paper steps, preflight checks, and building the plain objects a run takes.

Imports layers 0-2; below it nothing sees a Scenario, only the plain values built here.
"""
