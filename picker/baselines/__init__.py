"""Baselines stage: what a picker is judged against (a member alone, a uniform-random picker, random actions, the oracle)."""
