"""The timeline tables (picker.stats.tables): the traced episodes of each configuration's first seed, the oracle's too."""

from __future__ import annotations

import numpy as np

from picker.stats.ingest import Run
from picker.stats.tables import timeline_q_table, timeline_table


def _trace(member: np.ndarray, condition: np.ndarray, q: np.ndarray, term: int) -> dict[str, np.ndarray]:
    steps = member.size
    decision = np.arange(steps) % term == 0
    return {"members": np.array(["front", "hind"]), "step_episode": np.zeros(steps, int), "step_member": member,
            "step_reward": np.ones(steps), "step_condition": condition, "step_decision": decision,
            "decision_episode": np.zeros(int(decision.sum()), int), "decision_step": np.flatnonzero(decision),
            "decision_q": q}


def test_the_oracle_is_a_timeline_panel_of_its_own_without_q_values() -> None:
    condition = np.repeat([0, 1, 0], 4)  # switches every 4 steps
    picker = np.repeat([0, 0, 1], 4)  # keeps the first member through the first switch
    runs = [Run("pipeline", "Ant", "picker", "switching/paper/k4", scenario="switching", variant="paper", term=4, seed=s,
                trace=_trace(picker if s == 1 else 1 - picker, condition, np.arange(6.0).reshape(3, 2), 4))
            for s in (1, 2)]
    runs.append(Run("pipeline", "Ant", "oracle", "switching/oracle", scenario="switching", seed=1,
                    trace=_trace(condition, condition, np.full((12, 2), np.nan), 1)))
    segments = timeline_table(runs)
    oracle = segments[segments["variant"] == "oracle"]
    assert oracle["term"].unique().tolist() == [1]
    assert oracle[["start", "end", "member", "condition"]].values.tolist() == [
        [0, 4, "front", 0], [4, 8, "hind", 1], [8, 12, "front", 0]]
    assert oracle["decisions"].tolist() == [4, 4, 4]
    picked = segments[segments["variant"] == "paper"]
    assert picked["seed"].unique().tolist() == [1]  # the first seed only
    # a segment ends where the member or the condition changes
    assert picked[["start", "end", "member", "condition"]].values.tolist() == [
        [0, 4, "front", 0], [4, 8, "front", 1], [8, 12, "hind", 0]]
    q = timeline_q_table(runs)
    assert set(q["variant"]) == {"paper"} and len(q) == 3 * 2
