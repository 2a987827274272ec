"""What a run scores and what a scenario's pickers are measured against: its members' rewards, its best member."""

from __future__ import annotations

import numpy as np

from picker.stats.collect import Collection
from picker.stats.ingest import Run


def final_mean(run: Run) -> float:
    return float(np.mean(run.final_returns)) if run.final_returns is not None else float("nan")


def run_score(run: Run) -> float:
    """A run's score for aggregates: its final-evaluation mean, else its last curve point's mean."""
    if run.final_returns is not None:
        return final_mean(run)
    return run.curve[-1].mean if run.curve else float("nan")


def scenario_rewards(c: Collection, env: str, scenario: str) -> dict[str, float]:
    """Member -> reward that chose it (scenario json), else member -> mean final over seeds of the member baseline."""
    record = c.scenarios.get(env, {}).get(scenario)
    if record:
        return {str(m["name"]): float(m["mean"]) for m in record["members"]}
    out: dict[str, list[float]] = {}
    for run in c.runs:
        if run.kind == "member" and run.env == env and run.scenario == scenario and run.final_returns is not None:
            out.setdefault(run.member, []).append(final_mean(run))
    return {k: float(np.mean(v)) for k, v in out.items()}


def best_member(c: Collection, env: str, scenario: str) -> tuple[str, list[float]]:
    """(name, per-seed final means) of the member baseline with the highest mean over seeds; ("", []) if none."""
    by_member: dict[str, list[float]] = {}
    for run in c.runs:
        if run.kind == "member" and run.env == env and run.scenario == scenario and run.final_returns is not None:
            by_member.setdefault(run.member, []).append(final_mean(run))
    if not by_member:
        return "", []
    name = max(sorted(by_member), key=lambda m: np.mean(by_member[m]))
    return name, by_member[name]


def scenario_configs(c: Collection) -> dict[tuple[str, str], dict[str, list[Run]]]:
    """(env, scenario) -> label -> runs of the scenario's kinds (picker, member, random_picker)."""
    out: dict[tuple[str, str], dict[str, list[Run]]] = {}
    for run in c.runs:
        if run.kind in ("picker", "member", "random_picker") and run.scenario:
            out.setdefault((run.env, run.scenario), {}).setdefault(run.label, []).append(run)
    return out
