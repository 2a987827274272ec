"""A member-set fixture (config ``scenarios.per_seed``): the single-env fixture of :mod:`report_fixtures` with each
scenario built once per sub-policy training seed (``similar-s0``, ``similar-s1``, ``differ-s0``, ``differ-s1``), and
claims_across_sets.csv and variance_split.csv as the stats stage computes them.

Every per-scenario table's rows of ``similar`` (``differ``) are given to ``similar-s0`` (``differ-s0``) and copied to
the seed-1 set, except that ``differ-s1`` is not built (scenario_checks.csv says why; it has no claims rows, so it
is absent across sets) and C1's headline on ``similar-s1`` is not supported. claims_across_sets.csv comes from
:func:`picker.stats.claims.across.across_sets_table`, variance_split.csv from
:func:`picker.stats.variance.variance_split_table` on two sets of three picker seeds with a known split, and
aggregates_ / improvement_ / profiles_across_sets.csv from :func:`picker.stats.rliable_tasks.rliable_across_sets` on
a small collection (:func:`rliable_sets_collection`: the similar family's two sets; differ's one built set has no
across).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from picker import layout
from picker.config import Config
from picker.stats.claims.across import across_sets_table
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.rliable_tasks import rliable_across_sets
from picker.stats.settings import Settings
from picker.stats.variance import variance_split_table
from report_fixtures import ENV, scenario_record, write_fixture

FAMILIES = {"similar": ["similar-s0", "similar-s1"], "differ": ["differ-s0", "differ-s1"]}
UNBUILT = {(ENV, "differ-s1"): "distance 0.01 below the split threshold 0.1"}


#: the tables whose similar rows similar-s1 gets a copy of; the other per-scenario tables' rows are seed 0's only
COPIED = ("claims", "claim_cost", "selection_summary", "figure6")


def _per_set(name: str, frame: pd.DataFrame) -> pd.DataFrame:
    """A per-scenario table's rows on the member sets: seed 0's as given, seed 1's a copy (:data:`COPIED`; no
    differ-s1 rows)."""
    if "scenario" not in frame.columns or frame.empty:
        return frame
    s0 = frame.assign(scenario=frame["scenario"].map(lambda s: f"{s}-s0" if s in FAMILIES else s))
    if name not in COPIED:
        return s0
    s1 = frame[frame["scenario"] == "similar"].assign(scenario="similar-s1")
    return pd.concat([s0, s1], ignore_index=True)


def variance_runs() -> pd.DataFrame:
    """Two similar member sets of three picker seeds at term 6: set means 100 and 120, seeds at mean - 5, mean,
    mean + 5 (MSW = 25, MSB = 3 * 200 = 600: between (600 - 25) / 3 = 191.67)."""
    rows = [{"env": ENV, "family": "similar", "member_set": i, "variant": "paper", "term": 6, "seed": seed,
             "score": mean + d} for i, mean in enumerate((100.0, 120.0)) for seed, d in enumerate((-5.0, 0.0, 5.0))]
    return pd.DataFrame(rows)


def rliable_sets_collection(seeds: tuple[int, ...] = (0, 1, 2, 3)) -> Collection:
    """Random actions at 0; on similar-s0 members ppo 100 and sac 80, on similar-s1 ppo 100 and sac 120 (each set
    its own best member); on both, and on differ-s0 alone, pickers at terms 1 and 6 (50 + 10 seed, + 20 at term 6)
    and random pickers (30 + seed)."""
    c = Collection()
    for name, members in (("similar-s0", {"ppo": 100.0, "sac": 80.0}), ("similar-s1", {"ppo": 100.0, "sac": 120.0}),
                          ("differ-s0", {"ppo": 100.0, "sac": 20.0})):
        for seed in seeds:
            for member, level in members.items():
                c.runs.append(Run("pipeline", ENV, "member", f"{name}/member-{member}", scenario=name, member=member,
                                  seed=seed, final_returns=np.array([level + seed])))
            for term in (1, 6):
                c.runs.append(Run("pipeline", ENV, "picker", f"{name}/paper/k{term}", scenario=name, variant="paper",
                                  term=term, seed=seed, final_returns=np.array([50.0 + 10 * seed + 20 * (term == 6)])))
                c.runs.append(Run("pipeline", ENV, "random_picker", f"{name}/random/k{term}", scenario=name,
                                  term=term, seed=seed, final_returns=np.array([30.0 + seed])))
    c.runs += [Run("pipeline", ENV, "random_actions", "random-actions", seed=seed, final_returns=np.array([0.0]))
               for seed in seeds]
    return c


def write_sets_fixture(root: Path, **kw: Any) -> dict[str, Any]:
    """:func:`report_fixtures.write_fixture` with member sets: config ``scenarios.per_seed`` and seeds 0-1, the
    per-scenario tables on the sets, four scenario records, scenario_checks.csv, claims_across_sets.csv,
    variance_split.csv and the three rliable tables across sets (stats.json lists them all)."""
    fx = write_fixture(root, **kw)
    stats_dir, tables = fx["stats_dir"], fx["tables"]
    written = {name: _per_set(name, frame) for name, frame in tables.items() if "scenario" in frame.columns}
    claims = written["claims"]
    c1 = (claims["scenario"] == "similar-s1") & (claims["claim_id"] == "C1") & claims["headline"].astype(bool)
    claims.loc[c1, ["verdict", "ci_low", "ci_high"]] = ("not supported", 0.0, 0.22)
    written["scenario_checks"] = pd.DataFrame(
        [{"env": ENV, "scenario": name, "rule": family, "built": (ENV, name) not in UNBUILT,
          "reason": UNBUILT.get((ENV, name), "")} for family, names in FAMILIES.items() for name in names])
    s = Settings(confidence=0.95, bootstrap_reps=50, seed=12345, profile_points=5)
    written["claims_across_sets"] = across_sets_table(claims, s, FAMILIES, UNBUILT)
    written["variance_split"] = variance_split_table(variance_runs(), set_costs={(ENV, "similar"): 4.0},
                                                     confidence=0.95)
    written.update(rliable_across_sets(rliable_sets_collection(), s, FAMILIES))
    for name, frame in written.items():
        frame = frame.reindex(columns=list(frame.columns) + [c for c in layout.TABLES[name].columns
                                                             if c not in frame.columns])
        frame.to_csv(stats_dir / f"{name}.csv", index=False)
    tables.update(written)
    records = []
    evaluations = tables["evaluations"]
    for family, names in FAMILIES.items():
        for name in names:
            record = root / layout.SCENARIO_JSON.format(env=ENV, scenario=name)
            record.parent.mkdir(parents=True, exist_ok=True)
            base = scenario_record(family, evaluations)  # seed 0's checkpoints, named as the set's seed's
            members = [dict(m, seed=int(name.rsplit("-s", 1)[1])) for m in base["members"]]
            record.write_text(json.dumps(dict(base, name=name, members=members)))
            records.append(record)
    raw = json.loads(fx["stats_json"].read_text())
    raw["tables"].update({k: json.loads(v.to_json(orient="records")) for k, v in written.items()})
    raw["metadata"]["files"] = [str(r.relative_to(root)) for r in records]
    fx["stats_json"].write_text(json.dumps(raw))
    config = dict(fx["config"], seeds=[0, 1], scenarios={"per_seed": True, **fx["config"]["scenarios"]})
    fx["config_json"].write_text(json.dumps({"config": config, "sha256": "0" * 64,
                                             "resolved": Config.from_dict(config).resolved(),
                                             "versions": {"stable-baselines3": "2.9.0", "rliable": "1.2.0"}}))
    return {**fx, "config": config, "tables": tables, "scenario_records": records}
