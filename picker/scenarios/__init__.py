"""Scenario stage: choose each scenario's member sub-policies (build.py) and check scenarios in the config (checks.py)."""
