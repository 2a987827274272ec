"""rliable across member sets (picker/stats/rliable_tasks.py, :func:`rliable_across_sets`): the stratified bootstrap
over (picker seeds x member sets) of one scenario family on one env, config ``scenarios.per_seed``.

The fixture: env A, the ``similar`` family's three member sets ``similar-s0``, ``similar-s1``, ``similar-s2``, four
picker seeds each, random actions at 0. Each set has its own members: ppo 100 and sac 80 on s0 (best ppo), ppo 100
and sac 120 on s1 (best sac), ppo 50 and sac 40 on s2 (best ppo), every seed the same return, so each set's best
member normalises to exactly 1. The picker at term 6 returns 50 + 10 seed on s0, 60 on every seed of s1 and 40 +
20 seed on s2; at term 1, 30 on every seed of every set; the random picker 10 + seed.
"""

from __future__ import annotations

import numpy as np
import pytest

from picker.stats import aggregate as agg
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.rliable_tasks import (SET_TABLES, TASK_TABLES, descriptive, rliable_across_sets,
                                        rliable_across_tasks, set_matrices)
from picker.stats.settings import COLUMNS, Settings

SETS3 = ("similar-s0", "similar-s1", "similar-s2")
FAMILIES = {"similar": list(SETS3)}
MEMBERS = {"similar-s0": {"ppo": 100.0, "sac": 80.0}, "similar-s1": {"ppo": 100.0, "sac": 120.0},
           "similar-s2": {"ppo": 50.0, "sac": 40.0}}
K6 = {"similar-s0": lambda seed: 50.0 + 10 * seed, "similar-s1": lambda seed: 60.0,
      "similar-s2": lambda seed: 40.0 + 20 * seed}
S = Settings(bootstrap_reps=100, profile_points=5)


def _run(env: str, kind: str, label: str, seed: int, value: float, **keys) -> Run:
    return Run("pipeline", env, kind, label, seed=seed, final_returns=np.array([value]), **keys)


def sets_collection(envs: tuple[str, ...] = ("A",), seeds: tuple[int, ...] = (0, 1, 2, 3),
                    k6=K6) -> Collection:
    """The module's fixture on each of ``envs``."""
    c = Collection()
    for env in envs:
        for name in SETS3:
            for seed in seeds:
                for member, level in MEMBERS[name].items():
                    c.runs.append(_run(env, "member", f"{name}/member-{member}", seed, level, scenario=name,
                                       member=member))
                for term, value in ((1, 30.0), (6, k6[name](seed))):
                    c.runs.append(_run(env, "picker", f"{name}/paper/k{term}", seed, value, scenario=name,
                                       variant="paper", term=term))
                    c.runs.append(_run(env, "random_picker", f"{name}/random/k{term}", seed, 10.0 + seed,
                                       scenario=name, term=term))
        c.runs += [_run(env, "random_actions", "random-actions", seed, 0.0) for seed in seeds]
    return c


def _only(frame, **keys):
    for column, value in keys.items():
        frame = frame[frame[column] == value]
    assert len(frame) == 1, keys
    return frame.iloc[0]


def test_each_member_set_is_normalised_by_its_own_best_member() -> None:
    (g,) = set_matrices(sets_collection(), S, FAMILIES)
    assert (g.env, g.scenario, g.strata) == ("A", "similar", SETS3)
    assert set(g.matrices) == {"similar/paper/k1", "similar/paper/k6", "similar/random/k1", "similar/random/k6",
                               "similar/best-member"}
    k6 = g.matrices["similar/paper/k6"]
    assert k6.seeds == (0, 1, 2, 3) and k6.scores.shape == (4, 3) and k6.strata == SETS3
    seeds = np.arange(4)
    assert k6.scores[:, 0] == pytest.approx((50 + 10 * seeds) / 100)  # s0: best member ppo, 100
    assert k6.scores[:, 1] == pytest.approx(np.full(4, 60 / 120))  # s1: best member sac, 120
    assert k6.scores[:, 2] == pytest.approx((40 + 20 * seeds) / 50)  # s2: best member ppo, 50
    best = g.matrices["similar/best-member"]
    assert best.kind == "member" and best.scores == pytest.approx(np.ones((4, 3)))
    for name, (member, level) in (("similar-s0", ("ppo", 100)), ("similar-s1", ("sac", 120)),
                                  ("similar-s2", ("ppo", 50))):
        assert (f"{name}: (score - 0) / ({level} - 0); random: random_actions mean over 4 seeds; reference: best "
                f"member {member} final mean over 4 seeds") in g.normalization


def test_the_bootstrap_resamples_picker_seeds_within_each_set() -> None:
    # every set's runs identical (term 1: 30 on every seed): no resample can move anything, zero width, although
    # the three sets' normalised scores differ (30/100, 30/120, 30/50): the sets are strata, not runs
    out = rliable_across_sets(sets_collection(), S, FAMILIES)
    aggs = out["aggregates_across_sets"]
    k1 = _only(aggs, label="similar/paper/k1", metric="mean")
    assert k1.estimate == pytest.approx(np.mean([0.3, 0.25, 0.6]))
    assert k1.ci_low == pytest.approx(k1.estimate) and k1.ci_high == pytest.approx(k1.estimate)
    # term 6: s1's identical runs add no width; the mean over sets is (mean_s0 + 0.5 + mean_s2) / 3, so its
    # interval is at most (range of s0 + range of s2) / 3 wide (0.3 + 2.4) / 3 = 0.9, and is what rliable's
    # stratified bootstrap gives on the matrices themselves (one call over every label, as the table makes it)
    k6 = _only(aggs, label="similar/paper/k6", metric="mean")
    assert 0 < k6.ci_high - k6.ci_low <= 0.9
    (g,) = set_matrices(sets_collection(), S, FAMILIES)
    direct = agg.aggregate_metrics({label: m.scores for label, m in g.matrices.items()}, S.bootstrap_reps,
                                   S.confidence, S.seed)["similar/paper/k6"]["mean"]
    assert (k6.estimate, k6.ci_low, k6.ci_high) == pytest.approx(direct)
    # only s1 varying: the width is s1's alone, a third of what s1 would give as the only stratum
    flat = {name: (lambda seed: 60.0) for name in SETS3}
    one = dict(flat, **{"similar-s1": lambda seed: 60.0 + 12.0 * seed})
    row = _only(rliable_across_sets(sets_collection(k6=one), S, FAMILIES)["aggregates_across_sets"],
                label="similar/paper/k6", metric="mean")
    alone = agg.aggregate_metrics({"s1": ((60.0 + 12.0 * np.arange(4)) / 120)[:, None]}, S.bootstrap_reps,
                                  S.confidence, S.seed)["s1"]["mean"]
    assert 0 < row.ci_high - row.ci_low <= (alone[2] - alone[1]) / 3 * 1.5 and alone[2] - alone[1] <= 36 / 120


def test_rows_are_labelled_by_the_family_and_env_and_say_they_are_descriptive() -> None:
    out = rliable_across_sets(sets_collection(), S, FAMILIES)
    assert tuple(out) == SET_TABLES
    status = "descriptive: percentile bootstrap, coverage untested at 4 picker seeds x 3 member sets; decides nothing"
    assert descriptive(4, 3) == ("descriptive: percentile bootstrap, coverage untested at 4 runs x 3 tasks; "
                                 "decides nothing")  # the task tables' words, as before member sets
    for name, frame in out.items():
        assert list(frame.columns) == COLUMNS[name] and not frame.empty, name
        assert set(frame.env) == {"A"} and set(frame.scenario) == {"similar"}
        assert set(frame.n_sets) == {3} and set(frame.sets) == {"similar-s0 similar-s1 similar-s2"}
        assert set(frame.status) == {status}, name
        assert frame.label.str.startswith("similar/").all()
    aggs = out["aggregates_across_sets"]
    assert set(aggs.metric) == {"iqm", "median", "mean", "optimality_gap"} and set(aggs.seeds) == {"0 1 2 3"}
    best = _only(aggs, label="similar/best-member", metric="iqm")
    assert (best.kind, best.estimate, best.ci_low, best.ci_high) == ("member", 1.0, 1.0, 1.0)
    imp = out["improvement_across_sets"]
    k6 = imp[imp.term == 6]
    assert set(k6.baseline) == {"similar/best-member", "similar/random/k6"}
    # every picker seed at k6 (40-100) beats every random picker seed (10-13) on every set
    assert _only(k6, baseline="similar/random/k6").probability == pytest.approx(1.0)
    assert set(out["profiles_across_sets"].label) == set(aggs.label)
    assert "n_tasks" not in aggs.columns and "tasks" not in aggs.columns


def test_seeds_are_taken_in_order_and_what_is_left_out_is_named() -> None:
    c = sets_collection(seeds=(0, 1, 2, 3, 4, 5))
    # s2 has only the first four picker seeds; k1 is lost on s2 altogether
    c.runs = [r for r in c.runs if not (r.scenario == "similar-s2" and (r.seed or 0) >= 4)
              and r.label != "similar-s2/paper/k1"]
    (g,) = set_matrices(c, S, FAMILIES)
    assert "similar/paper/k1" not in g.matrices
    assert "similar/paper/k1 left out (not on similar-s2)" in g.normalization
    k6 = g.matrices["similar/paper/k6"]
    assert k6.seeds == (0, 1, 2, 3)  # the seeds every set has, in order: never chosen
    assert "similar/paper/k6: seeds 4 5 left out (not on every member set)" in g.normalization
    aggs = rliable_across_sets(c, S, FAMILIES)["aggregates_across_sets"]
    assert set(aggs.n_runs) == {4} and "similar/paper/k1" not in set(aggs.label)
    assert aggs.status.str.contains("at 4 picker seeds x 3 member sets").all()


def test_a_set_not_built_or_without_a_normalisation_is_left_out_and_named() -> None:
    c = sets_collection()
    # s2's record: members 100 and 200 around a common return of 100, far beyond the split distance: not built
    c.scenarios["A"] = {"similar-s2": {"name": "similar-s2", "rule": "similar", "target": 100.0, "members": [
        {"name": "ppo", "mean": 100.0}, {"name": "sac", "mean": 200.0}]}}
    (g,) = set_matrices(c, S, FAMILIES)
    assert g.strata == ("similar-s0", "similar-s1")
    assert "similar-s2 left out (not built: its members not split by the rule)" in g.normalization
    aggs = rliable_across_sets(c, S, FAMILIES)["aggregates_across_sets"]
    assert set(aggs.sets) == {"similar-s0 similar-s1"} and set(aggs.n_sets) == {2}
    assert aggs.status.str.endswith("x 2 member sets; decides nothing").all()
    # no member baselines and no record on s1: no reference to normalise by; one set left: no rows at all
    c.runs = [r for r in c.runs if not (r.scenario == "similar-s1" and r.kind == "member")]
    assert set_matrices(c, S, FAMILIES) == []
    assert all(frame.empty for frame in rliable_across_sets(c, S, FAMILIES).values())
    c2 = sets_collection()
    c2.runs = [r for r in c2.runs if not (r.scenario == "similar-s1" and r.kind == "member")]
    (g,) = set_matrices(c2, S, FAMILIES)
    assert g.strata == ("similar-s0", "similar-s2")
    assert "similar-s1 left out (none: no member baselines and no scenario rewards" in g.normalization


def test_each_env_has_its_own_rows() -> None:
    few = Settings(bootstrap_reps=20, profile_points=2)
    aggs = rliable_across_sets(sets_collection(envs=("A", "B")), few, FAMILIES)["aggregates_across_sets"]
    assert list(dict.fromkeys(aggs.env)) == ["A", "B"]
    a, b = (aggs[aggs.env == env].drop(columns="env").reset_index(drop=True) for env in ("A", "B"))
    assert a.equals(b)  # the same runs on both envs: the same rows, each over its env's sets


def test_without_member_sets_the_tables_are_empty() -> None:
    c = sets_collection()
    for families in ({}, {"similar": ["similar-s0"]}):  # no member sets; one set (no across)
        out = rliable_across_sets(c, S, families)
        assert tuple(out) == SET_TABLES
        assert all(frame.empty and list(frame.columns) == COLUMNS[name] for name, frame in out.items())
    # the task tables are untouched by member sets: each set is a scenario of its own there, on one task: none
    assert all(frame.empty for frame in rliable_across_tasks(c, S, ("A",)).values())
    assert tuple(rliable_across_tasks(c, S, ("A",))) == TASK_TABLES
