"""A two-env (two-task) fixture: the single-env fixture of :mod:`report_fixtures`, its claims also on a second env,
and the four across-task tables as the stats stage computes them.

The across-task tables come from the real stats functions: claims_across_tasks.csv from
:func:`picker.stats.claims.across.across_tasks_table` on the two envs' claims rows, and aggregates_ /
improvement_ / profiles_across_tasks.csv from :func:`picker.stats.rliable_tasks.rliable_across_tasks` on a small
two-env collection (random actions, two members, pickers at terms 1 and 6 and random pickers, four seeds a task).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from picker import layout
from picker.config import Config
from picker.stats.claims.across import across_tasks_table
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.rliable_tasks import rliable_across_tasks
from picker.stats.settings import Settings
from report_fixtures import ENV, write_fixture

ENV2 = "HopperBulletEnv-v0"
TASKS = (ENV, ENV2)


def second_task_claims(claims: pd.DataFrame) -> pd.DataFrame:
    """The fixture's claims rows on ENV2: the same, except C3, whose headline (9 of 12 seeds beyond there:
    inconclusive) has all 12 seeds beyond here: supported (the exact sign test: 2^-12 < 0.05)."""
    other = claims.assign(env=ENV2)
    c3 = (other["claim_id"] == "C3") & other["headline"]
    other.loc[c3, ["measurement", "ci_low", "ci_high", "verdict", "needed", "n_needed"]] = (
        1.0, 0.78, 1.0, "supported", "", np.nan)
    return other


def rliable_collection(envs: tuple[str, ...] = TASKS, seeds: tuple[int, ...] = (0, 1, 2, 3)) -> Collection:
    """Per env: random actions at 0, members ppo (100) and sac (80 on the first env, 120 on the second), pickers at
    terms 1 and 6 (50 + 10 seed, + 20 at term 6) and random pickers (30 + seed), on both scenarios."""
    c = Collection()
    for i, env in enumerate(envs):
        for scenario in ("similar", "differ"):
            for seed in seeds:
                for member, level in {"ppo": 100.0, "sac": 80.0 if i == 0 else 120.0}.items():
                    c.runs.append(Run("pipeline", env, "member", f"{scenario}/member-{member}", scenario=scenario,
                                      member=member, seed=seed, final_returns=np.array([level + seed])))
                for term in (1, 6):
                    c.runs.append(Run("pipeline", env, "picker", f"{scenario}/paper/k{term}", scenario=scenario,
                                      variant="paper", term=term, seed=seed,
                                      final_returns=np.array([50.0 + 10 * seed + (20 if term == 6 else 0)])))
                    c.runs.append(Run("pipeline", env, "random_picker", f"{scenario}/random/k{term}",
                                      scenario=scenario, term=term, seed=seed, final_returns=np.array([30.0 + seed])))
        for seed in seeds:
            c.runs.append(Run("pipeline", env, "random_actions", "random-actions", seed=seed,
                              final_returns=np.array([0.0])))
    return c


def across_tables(claims: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """The four across-task tables over :data:`TASKS`, from the stats stage's own functions."""
    s = Settings(confidence=0.95, bootstrap_reps=50, seed=12345, profile_points=5)
    return {"claims_across_tasks": across_tasks_table(claims, s, TASKS),
            **rliable_across_tasks(rliable_collection(), s, TASKS)}


def write_two_env_fixture(root: Path, **kw: Any) -> dict[str, Any]:
    """:func:`report_fixtures.write_fixture` on two envs: claims.csv and claim_cost.csv on both, the four
    across-task tables beside them, config.json's envs both (stats.json lists the new tables too)."""
    fx = write_fixture(root, **kw)
    stats_dir = fx["stats_dir"]
    tables = fx["tables"]
    claims = pd.concat([tables["claims"], second_task_claims(tables["claims"])], ignore_index=True)
    cost = pd.concat([tables["claim_cost"], tables["claim_cost"].assign(env=ENV2)], ignore_index=True)
    written = {"claims": claims, "claim_cost": cost, **across_tables(claims)}
    for name, frame in written.items():
        frame = frame.reindex(columns=list(frame.columns) + [c for c in layout.TABLES[name].columns
                                                             if c not in frame.columns])
        frame.to_csv(stats_dir / f"{name}.csv", index=False)
    tables.update(written)
    raw = json.loads(fx["stats_json"].read_text())
    raw["tables"].update({k: json.loads(v.to_json(orient="records")) for k, v in written.items()})
    fx["stats_json"].write_text(json.dumps(raw))
    config = dict(fx["config"], envs=list(TASKS))
    fx["config_json"].write_text(json.dumps({"config": config, "sha256": "0" * 64,
                                             "resolved": Config.from_dict(config).resolved(),
                                             "versions": {"stable-baselines3": "2.9.0", "rliable": "1.2.0"}}))
    return {**fx, "config": config, "tables": tables}
