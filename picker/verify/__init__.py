"""Checking a recorded run: ``python -m picker verify RESULTS`` reruns a sample of its jobs from its recorded config
and compares them with the record bit for bit (picker/verify/cli.py; the comparison rules are picker/compare.py's)."""
