"""What one more seed of a claim's configurations costs (claim_cost.csv), from the runs' own timings."""

from __future__ import annotations

import math

import numpy as np

from picker.stats.ingest import Run


def seed_seconds(run: Run, final_eval_estimate: float) -> float:
    """Seconds one more seed of ``run``'s configuration costs: a picker's training and final evaluation (an added
    seed runs no curve evaluations), a baseline's final evaluation estimated as the pickers' (the same episodes
    and env; baselines record no timing, so that their final.json stays a pure result)."""
    if run.kind == "picker":
        if run.phase_seconds is None:
            return math.nan
        return run.phase_seconds["train"] + run.phase_seconds["final_eval"]
    return final_eval_estimate


def cost_per_seed(uses: list[Run], final_eval_estimate: float) -> tuple[int, float]:
    """(configurations, seconds) one more seed of a claim costs: the mean over each configuration's runs, summed."""
    by_label: dict[str, list[float]] = {}
    for run in uses:
        by_label.setdefault(f"{run.kind}:{run.label}", []).append(seed_seconds(run, final_eval_estimate))
    return len(by_label), float(sum(np.nanmean(v) if np.isfinite(v).any() else math.nan for v in by_label.values()))
