"""Claims across member sets (picker/stats/claims/across.py, :func:`across_sets_table`): the across-task questions
with member sets (``scenarios.per_seed``: ``similar-s0``, ``similar-s1``, ...) as the strata.

The claims frames are those of tests/stats/test_claims_across.py (a toy claim "the picker's return is above 100"):
every seed at 150 (supported), at 50 (not supported), 4 of 7 above (inconclusive). One-look sign test at
alpha = 0.05: n of n beyond has p = 2^-n, so 5 of 5 (p 0.031) decides at alpha but not at alpha / 2 = 0.025; 7 of
7 (p 0.0078) decides at alpha / 3 = 0.0167.
"""

from __future__ import annotations

import pandas as pd
import pytest

from picker.config import Config
from picker.stats.claims.across import SET_COLUMNS, across_sets_table, across_tasks_table
from picker.stats.tables import Settings
from test_claims_across import AGAINST, SPLIT, SUPPORTED, claims_of, collection

SETS3 = {"similar": ["similar-s0", "similar-s1", "similar-s2"]}


def sets_table(sets: dict[tuple[str, str], str], families: dict = SETS3, unbuilt: dict | None = None,
               **kw) -> pd.DataFrame:
    frame = across_sets_table(claims_of(collection(sets, **kw)), Settings(), families, unbuilt)
    assert list(frame.columns) == SET_COLUMNS
    return frame


def test_supported_on_every_member_set() -> None:
    frame = sets_table({("A", f"similar-s{i}"): SUPPORTED for i in range(3)})
    assert len(frame) == 1
    row = frame.iloc[0]
    assert (row.env, row.scenario, row.n_sets, row.supported, row.absent) == ("A", "similar", 3, 3, 0)
    assert (row.every_set, row.at_least_one_set, row.supported_corrected) == ("supported", "supported", 3)
    assert row.headline == "T1 similar/paper on A: supported on 3 of 3 member sets"
    assert row.sets == "similar-s0: supported; similar-s1: supported; similar-s2: supported"
    assert row.false_supports_bound == pytest.approx(3 * 0.05)  # S alpha, alpha = 1 - 0.95
    assert "on every member set: intersection-union over the member sets" in row.method
    assert "alpha / S = 0.01667" in row.assumes and row.detail.startswith("S = 3 member set(s)")


def test_split_member_sets_are_counted_and_each_question_answered() -> None:
    # s0: 7 of 7 beyond (supported even at alpha / 3); s1: 0 of 7 (not supported at alpha / 3); s2: 4 of 7
    frame = sets_table({("A", "similar-s0"): SUPPORTED, ("A", "similar-s1"): AGAINST, ("A", "similar-s2"): SPLIT})
    row = frame.iloc[0]
    assert (row.supported, row.not_supported, row.inconclusive) == (1, 1, 1)
    assert (row.every_set, row.at_least_one_set, row.supported_corrected) == ("not supported", "supported", 1)
    assert row.headline == "T1 similar/paper on A: supported on 1 of 3 member sets, not supported on 1, inconclusive on 1"


def test_at_least_one_needs_the_corrected_level() -> None:
    # 5 of 5 in each of 2 sets: supported on every set (each at alpha), but p = 1/32 > alpha / 2 on either
    frame = sets_table({("A", "similar-s0"): SUPPORTED, ("A", "similar-s1"): SUPPORTED},
                       {"similar": ["similar-s0", "similar-s1"]}, seeds={"A": 5})
    row = frame.iloc[0]
    assert (row.every_set, row.at_least_one_set, row.supported_corrected) == ("supported", "inconclusive", 0)


def test_an_unbuilt_member_set_is_absent_and_named() -> None:
    frame = sets_table({("A", "similar-s0"): SUPPORTED, ("A", "similar-s1"): SUPPORTED},
                       unbuilt={("A", "similar-s2"): "members not similar"})
    row = frame.iloc[0]
    assert (row.n_sets, row.absent) == (2, 1)
    assert row.sets.endswith("similar-s2: not built (members not similar)")
    assert row.headline == ("T1 similar/paper on A: supported on 2 of 2 member sets; not built on 1 (the rule could "
                            "not split its members there)")


def test_each_env_has_its_own_rows_and_the_task_table_is_as_before() -> None:
    # two tasks with two member sets each: one across-sets row per env; the across-task table still keys on the
    # scenario name, so each member set is a row over the tasks, as any scenario
    sets = {("A", "similar-s0"): SUPPORTED, ("A", "similar-s1"): SUPPORTED,
            ("B", "similar-s0"): AGAINST, ("B", "similar-s1"): SUPPORTED}
    claims = claims_of(collection(sets))
    frame = across_sets_table(claims, Settings(), {"similar": ["similar-s0", "similar-s1"]})
    assert list(frame.env) == ["A", "B"]
    assert list(frame.every_set) == ["supported", "not supported"]
    tasks = across_tasks_table(claims, Settings(), ("A", "B"))
    assert list(tasks.scenario) == ["similar-s0", "similar-s1"] and "n_sets" not in tasks.columns


def test_no_member_sets_no_rows() -> None:
    frame = sets_table({("A", "similar"): SUPPORTED}, families={})
    assert frame.empty and list(frame.columns) == SET_COLUMNS


def test_member_sets_of_the_config_in_seed_order() -> None:
    raw = {"envs": ["Pendulum-v1"], "budget": "smoke", "seeds": [2, 0],
           "subpolicies": {"algos": ["ppo", "sac"], "archs": ["mlp"]}, "picker": {"terms": [1]},
           "scenarios": {"per_seed": True, "similar": {"rule": "similar"}}}
    config = Config.from_dict(raw)
    assert config.member_sets == {"similar": ["similar-s0", "similar-s2"]} and list(config.scenarios) == ["similar-s0", "similar-s2"]
    raw["scenarios"]["per_seed"] = False
    assert Config.from_dict(raw).member_sets == {}


def test_the_stats_stage_writes_the_across_set_tables_with_per_seed(tmp_path) -> None:
    # the stats fixture's results written for two member sets (similar-s0, similar-s1) of 3 picker seeds each: the
    # same returns in both, so the between-set variance is estimated negative and truncated at 0
    import json

    from picker.stats import cli
    from stats_fixtures import make_results

    files = make_results(tmp_path, seeds=(0, 1, 2), scenario="similar-s0")
    files += make_results(tmp_path, seeds=(0, 1, 2), scenario="similar-s1")
    path = tmp_path / "results/config.json"
    record = json.loads(path.read_text())
    record["config"]["seeds"] = [0, 1]
    record["config"]["picker"]["seeds"] = [0, 1, 2]
    record["config"]["scenarios"] = {"per_seed": True, "similar": {"rule": "similar"}}
    path.write_text(json.dumps(record))
    assert cli.main(["--config", str(path), "--results", str(tmp_path / "results"), "--out", str(tmp_path / "stats"),
                     *sorted({str(f) for f in files})]) == 0
    sets = pd.read_csv(tmp_path / "stats/claims_across_sets.csv")
    assert len(sets) and set(sets.scenario) == {"similar"} and set(sets.n_sets) == {2}
    split = pd.read_csv(tmp_path / "stats/variance_split.csv")
    assert list(split.term) == [1, 6] and set(split.n_sets) == {2} and set(split.n_runs) == {6}
    assert split.truncated.all() and (split.between == 0).all() and (split.icc == 0).all()
    assert (split.set_cost > 0).all() and split.advice.str.startswith("more picker seeds").all()
    # rliable across the two sets: the family's labels, each set normalised by its own best member
    aggregates = pd.read_csv(tmp_path / "stats/aggregates_across_sets.csv")
    assert len(aggregates) and set(aggregates.scenario) == {"similar"} and set(aggregates.n_sets) == {2}
    assert set(aggregates.sets) == {"similar-s0 similar-s1"} and aggregates.label.str.startswith("similar/").all()
    assert aggregates.status.str.endswith("x 2 member sets; decides nothing").all()
    assert "similar-s0: (score - " in aggregates.normalization.iloc[0]
    stats = json.loads((tmp_path / "stats/stats.json").read_text())
    assert {"claims_across_sets", "aggregates_across_sets", "improvement_across_sets", "profiles_across_sets",
            "variance_split"} <= set(stats["tables"])
