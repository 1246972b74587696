"""Layer 4, trust: validate a log against the analytic model (model, forward dynamics, replay
and rerun checks, their tolerances) and check the MJCF against the closed forms.

Imports layers 0-4 (the log reader); the check's model of the arm never comes from MuJoCo.
"""
