"""Claims across tasks (picker/stats/claims/across.py) on hand-built claims frames of 2-3 tasks, and the rliable
score matrices across tasks (picker/stats/rliable_tasks.py) on hand-built collections.

The claims frames are claims.csv's own rows: a toy claim ("the picker's return is above 100, at every term") is
evaluated by :func:`picker.stats.claims.claims_table` on pickers of several envs (tasks) A, B, C whose seeds'
returns are chosen to give each verdict: every seed at 150 (supported), at 50 (not supported), 4 of 7 above
(inconclusive). One-look sign test at alpha = 0.05: n of n beyond has p = 2^-n, so 5 of 5 (p 0.031) decides at
alpha but not at alpha / 2 = 0.025; 7 of 7 (p 0.0078) decides at alpha / 3 and alpha / 6.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pandas as pd
import pytest

from picker.stats.claims import Ask, Bound, Configuration, Returns, claim, claims_table, paired_values
from picker.stats.claims.across import TaskHeadline, across, across_tasks_table, headline_counts
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.settings import COLUMNS
from picker.stats.signtest import sign_verdict
from picker.stats.tables import Settings, selections_table

SUPPORTED, AGAINST, SPLIT = "supported", "not supported", "split"
#: seed means of one task's pickers giving each verdict (7 seeds unless a test says otherwise)
MEANS = {SUPPORTED: 150.0, AGAINST: 50.0}


def _registry() -> dict:
    registry: dict = {}

    @claim("T1", "The picker's return is above 100", registry=registry)
    def above_100(x: Configuration) -> Iterator[Ask]:
        yield Returns(question="most runs return more than 100, at every term", bound=Bound("above", low=100.0),
                      parts=[(f"k{t}", paired_values([x.by_term[t]])) for t in x.terms], uses=x.runs(x.terms),
                      detail=f"the picker's return; terms {x.terms}; above 100")

    return registry


def _seed_means(kind: str, seeds: int) -> list[float]:
    if kind == SPLIT:
        return [150.0 if i < (seeds + 1) // 2 else 50.0 for i in range(seeds)]
    return [MEANS[kind]] * seeds


def collection(tasks: dict[tuple[str, str], str], seeds: dict[str, int] | None = None,
               terms: tuple[int, ...] = (6,), episodes: int = 3) -> Collection:
    """Pickers of (env, scenario) -> verdict kind, ``seeds[env]`` seeds each (default 7), three final episodes a
    seed around its mean."""
    c = Collection()
    for (env, scenario), kind in tasks.items():
        c.scenarios.setdefault(env, {})[scenario] = {"name": scenario, "rule": scenario, "members": [
            {"name": "ppo", "mean": 100.0}, {"name": "sac", "mean": 110.0}]}
        for seed, mean in enumerate(_seed_means(kind, (seeds or {}).get(env, 7))):
            for term in terms:
                c.runs.append(Run("pipeline", env, "picker", f"{scenario}/paper/k{term}", scenario=scenario,
                                  variant="paper", term=term, seed=seed,
                                  final_returns=mean + np.linspace(-1.0, 1.0, episodes)))
    return c


def claims_of(c: Collection, s: Settings | None = None) -> pd.DataFrame:
    return claims_table(c, selections_table(c.runs), s or Settings(), {}, registry=_registry())


def table(tasks: dict[tuple[str, str], str], envs: tuple[str, ...] | None = ("A", "B", "C"), **kw) -> pd.DataFrame:
    frame = across_tasks_table(claims_of(collection(tasks, **kw)), Settings(), envs)
    assert list(frame.columns) == COLUMNS["claims_across_tasks"]
    return frame


def row(frame: pd.DataFrame, scenario: str = "similar") -> pd.Series:
    mine = frame[frame.scenario == scenario]
    assert len(mine) == 1
    return mine.iloc[0]


def test_counts_headline_and_both_corrected_questions() -> None:
    r = row(table({("A", "similar"): SUPPORTED, ("B", "similar"): SUPPORTED, ("C", "similar"): AGAINST}))
    assert (r.n_tasks, r.supported, r.not_supported, r.inconclusive, r.absent) == (3, 2, 1, 0, 0)
    assert r.headline == "T1 similar/paper: supported on 2 of 3 tasks, not supported on 1"
    assert r.tasks == "A: supported; B: supported; C: not supported"
    # C: 7 of 7 below at alpha / 3 = 0.0167 (p 0.0078): "on every task" is not supported, by Bonferroni
    assert r.every_task == "not supported"
    # A: 7 of 7 above at alpha / 3: "on at least one task" is supported
    assert r.at_least_one_task == "supported" and r.supported_corrected == 2
    assert r.alpha == pytest.approx(0.05) and r.false_supports_bound == pytest.approx(0.15)
    assert "intersection-union" in r.method and "Bonferroni" in r.method
    assert "no correction needed" in r.assumes and "alpha / T = 0.01667" in r.assumes and "T alpha = 0.15" in r.assumes
    assert r.question == "most runs return more than 100, at every term" and r.claim == "The picker's return is above 100"


def test_every_task_supported_needs_no_correction_but_at_least_one_does() -> None:
    # 5 of 5 on both tasks: supported at alpha on each (p 1/32), so on every task (intersection-union, level
    # alpha); but not at alpha / 2 = 0.025 on either, so "on at least one task" stays open
    r = row(table({("A", "similar"): SUPPORTED, ("B", "similar"): SUPPORTED}, envs=("A", "B"),
                  seeds={"A": 5, "B": 5}))
    assert (r.supported, r.every_task, r.at_least_one_task, r.supported_corrected) == (2, "supported", "inconclusive", 0)
    assert r.headline == "T1 similar/paper: supported on 2 of 2 tasks"


def test_a_tie_in_verdicts_decides_both_questions() -> None:
    r = row(table({("A", "similar"): SUPPORTED, ("B", "similar"): AGAINST}, envs=("A", "B")))
    assert (r.supported, r.not_supported) == (1, 1)
    assert r.headline == "T1 similar/paper: supported on 1 of 2 tasks, not supported on 1"
    assert (r.every_task, r.at_least_one_task) == ("not supported", "supported")
    # an even split of runs on one task and nothing decided elsewhere: every count shown, nothing decided
    r = row(table({("A", "similar"): SPLIT, ("B", "similar"): SPLIT}, envs=("A", "B"), seeds={"A": 6, "B": 6}))
    assert (r.inconclusive, r.every_task, r.at_least_one_task) == (2, "inconclusive", "inconclusive")
    assert r.headline == "T1 similar/paper: supported on 0 of 2 tasks, inconclusive on 2"


def test_every_task_not_supported_says_not_supported_at_least_once() -> None:
    r = row(table({("A", "similar"): AGAINST, ("B", "similar"): AGAINST}, envs=("A", "B")))
    assert (r.every_task, r.at_least_one_task) == ("not supported", "not supported")


def test_an_absent_scenario_is_absent_not_a_failure() -> None:
    frame = table({("A", "similar"): SUPPORTED, ("B", "similar"): SUPPORTED, ("C", "similar"): SUPPORTED,
                   ("A", "differ"): SUPPORTED, ("B", "differ"): SUPPORTED})
    r = row(frame, "differ")
    assert (r.n_tasks, r.supported, r.not_supported, r.absent) == (2, 2, 0, 1)
    assert r.every_task == "supported"  # over the two tasks that have it: C is not a failure
    assert r.tasks == "A: supported; B: supported; C: absent"
    assert r.headline == "T1 differ/paper: supported on 2 of 2 tasks; absent on 1 (no differ scenario there)"
    assert r.false_supports_bound == pytest.approx(0.10)  # T = 2 tested, not 3 configured
    assert row(frame, "similar").n_tasks == 3


def test_parts_are_read_back_from_the_part_rows() -> None:
    # two terms: the headline shows the deciding part, each term has its own row; at alpha / (2 tasks x 2 parts)
    # = 0.0125, 7 of 7 below (p 0.0078) still says not supported
    claims = claims_of(collection({("A", "similar"): SUPPORTED, ("B", "similar"): AGAINST}, terms=(3, 6)))
    head = claims[claims.headline & (claims.env == "B")].iloc[0]
    parts = claims[(claims.role == "part") & (claims.env == "B") & (claims.level == head.level)
                   & (claims.quantity == head.quantity)]
    assert len(parts) == 2
    counts, looks = headline_counts(head.to_dict(), parts.to_dict("records"), (), 0.05)
    assert counts == ((0, 7), (0, 7)) and looks == ()
    r = row(across_tasks_table(claims, Settings(), ("A", "B")))
    assert (r.every_task, r.at_least_one_task) == ("not supported", "supported")


def test_a_within_run_headline_has_no_exact_count_and_stays_open_at_alpha_over_t() -> None:
    # one seed a task: the headline is within run (the sign test on 7 episodes, all above: supported at alpha);
    # its counts are not read back (a within-run count may be a range), so it is inconclusive at alpha / T
    c = collection({("A", "similar"): SUPPORTED, ("B", "similar"): SUPPORTED}, seeds={"A": 1, "B": 1}, episodes=7)
    claims = claims_of(c)
    assert set(claims[claims.headline].level) == {"within run"}
    r = row(across_tasks_table(claims, Settings(), ("A", "B")))
    assert (r.supported, r.every_task, r.at_least_one_task, r.supported_corrected) == (2, "supported", "inconclusive", 0)
    assert "no exact sign-test counts in the headline rows of A, B" in r.detail


def test_counts_that_do_not_give_the_rows_verdict_are_not_used() -> None:
    head = {"level": "across runs", "method": "sign test (exact)", "n": 5, "measurement": 1.0, "verdict": "inconclusive"}
    assert headline_counts(head, [], (), 0.05) == (None, ())
    assert headline_counts({**head, "verdict": "supported"}, [], (), 0.05) == (((5, 5),), ())
    assert headline_counts({**head, "verdict": "supported", "measurement": 0.9}, [], (), 0.05) == (None, ())  # 4.5 of 5


def test_group_sequential_rows_are_recomputed_over_the_audits_looks() -> None:
    looks = tuple(range(4, 13))
    s = Settings(looks=looks, n_seeds=9)
    claims = claims_of(collection({("A", "similar"): SUPPORTED, ("B", "similar"): SUPPORTED}, seeds={"A": 9, "B": 9}),
                       s)
    head = claims[claims.headline & (claims.env == "A")].iloc[0]
    assert head.method == "sign test (exact, group-sequential)" and head.verdict == "supported"
    counts, used = headline_counts(head.to_dict(), [], looks, 0.05)
    assert counts == ((9, 9),) and used == looks
    task = TaskHeadline("A", "supported", counts, used)
    assert task.at(0.025) == sign_verdict(9, 9, 0.025, 1, looks).verdict
    assert row(across_tasks_table(claims, s, ("A", "B"))).at_least_one_task == task.at(0.025)


def test_across_on_no_tasks_and_one_task() -> None:
    assert across([], 0.05).every == "inconclusive" and across([], 0.05).any == "inconclusive"
    one = across([TaskHeadline("A", "supported", ((5, 5),))], 0.05)
    assert (one.every, one.any) == ("supported", "supported")  # T = 1: alpha / T = alpha


def test_a_single_env_config_has_no_rows() -> None:
    claims = claims_of(collection({("A", "similar"): SUPPORTED}))
    for envs in (("A",), None):
        frame = across_tasks_table(claims, Settings(), envs)
        assert frame.empty and list(frame.columns) == COLUMNS["claims_across_tasks"]


# ---------------- rliable across tasks ----------------
def rliable_collection(envs=("A", "B"), seeds=(0, 1, 2, 3), differ_on=("A", "B")) -> Collection:
    """On each env: random actions at 0, members ppo (100) and sac (80 on A, 120 on B: the best member differs),
    pickers at terms 1 and 6 and a random picker at each term; picker returns 50 + 10 seed (+ 20 at term 6)."""
    c = Collection()
    for env in envs:
        for scenario in ("similar", "differ"):
            if scenario == "differ" and env not in differ_on:
                continue
            for seed in seeds:
                members = {"ppo": 100.0, "sac": 80.0 if env == "A" else 120.0}
                for member, level in members.items():
                    c.runs.append(Run("pipeline", env, "member", f"{scenario}/member-{member}", scenario=scenario,
                                      member=member, seed=seed, final_returns=np.array([level + seed])))
                for term in (1, 6):
                    c.runs.append(Run("pipeline", env, "picker", f"{scenario}/paper/k{term}", scenario=scenario,
                                      variant="paper", term=term, seed=seed,
                                      final_returns=np.array([50.0 + 10 * seed + (20 if term == 6 else 0)])))
                    c.runs.append(Run("pipeline", env, "random_picker", f"{scenario}/random/k{term}", scenario=scenario,
                                      term=term, seed=seed, final_returns=np.array([30.0 + seed])))
        for seed in seeds:
            c.runs.append(Run("pipeline", env, "random_actions", "random-actions", seed=seed,
                              final_returns=np.array([0.0])))
    return c


def test_score_matrices_are_normalised_per_task_on_the_common_seeds() -> None:
    from picker.stats.rliable_tasks import score_matrices

    c = rliable_collection()
    c.runs = [r for r in c.runs if not (r.env == "B" and r.seed == 3 and r.label == "similar/paper/k6")]  # a lost run
    by = {g.scenario: g for g in score_matrices(c, Settings(), ("A", "B"))}
    g = by["similar"]
    assert g.strata == ("A", "B") and set(g.matrices) == {"similar/paper/k1", "similar/paper/k6", "similar/random/k1",
                                                         "similar/random/k6", "similar/best-member"}
    k6 = g.matrices["similar/paper/k6"]
    assert k6.seeds == (0, 1, 2) and k6.scores.shape == (3, 2)  # seed 3 is not on B: left out on both tasks
    # best member: ppo on A (mean 101.5), sac on B (121.5); (score - 0) / (best mean - 0)
    assert k6.scores[:, 0] == pytest.approx(np.array([70.0, 80.0, 90.0]) / 101.5)
    assert k6.scores[:, 1] == pytest.approx(np.array([70.0, 80.0, 90.0]) / 121.5)
    best = g.matrices["similar/best-member"]
    assert best.scores.mean(axis=0) == pytest.approx([1.0, 1.0]) and best.kind == "member"


def test_rliable_tables_across_tasks_are_descriptive() -> None:
    from picker.stats.rliable_tasks import TASK_TABLES, rliable_across_tasks

    s = Settings(bootstrap_reps=50, profile_points=5)
    out = rliable_across_tasks(rliable_collection(envs=("A", "B", "C"), differ_on=("A", "B")), s, ("A", "B", "C"))
    assert tuple(out) == TASK_TABLES
    for name, frame in out.items():
        assert list(frame.columns) == COLUMNS[name] and not frame.empty, name
        assert frame.status.str.startswith("descriptive: percentile bootstrap, coverage untested at 4 runs x").all()
        assert frame.status.str.endswith("tasks; decides nothing").all()
    agg = out["aggregates_across_tasks"]
    assert set(agg.metric) == {"iqm", "median", "mean", "optimality_gap"}
    # the differ scenario is absent on C: its matrices are over A and B only
    assert set(agg[agg.scenario == "differ"].tasks) == {"A B"} and set(agg[agg.scenario == "similar"].tasks) == {"A B C"}
    assert set(agg[agg.scenario == "differ"].n_tasks) == {2}
    imp = out["improvement_across_tasks"]
    k6 = imp[(imp.scenario == "similar") & (imp.term == 6)]
    assert set(k6.baseline) == {"similar/best-member", "similar/random/k6"}
    # every picker seed at k6 (70-100) beats every random picker seed (30-33) on every task
    assert k6[k6.baseline == "similar/random/k6"].probability.iloc[0] == pytest.approx(1.0)
    assert set(out["profiles_across_tasks"].label) == set(agg.label)


def test_a_task_without_a_normalisation_is_left_out_and_said() -> None:
    from picker.stats.rliable_tasks import score_matrices

    c = rliable_collection(envs=("A", "B", "C"))
    c.runs = [r for r in c.runs if not (r.env == "C" and r.kind == "random_actions")]
    g = {g.scenario: g for g in score_matrices(c, Settings(), ("A", "B", "C"))}["similar"]
    assert g.strata == ("A", "B") and "C left out (none: no random_actions runs" in g.normalization


def test_rliable_across_one_task_has_no_rows() -> None:
    from picker.stats.rliable_tasks import rliable_across_tasks

    out = rliable_across_tasks(rliable_collection(envs=("A",)), Settings(bootstrap_reps=20), ("A",))
    assert all(frame.empty and list(frame.columns) == COLUMNS[name] for name, frame in out.items())
    out = rliable_across_tasks(rliable_collection(envs=("A",)), Settings(bootstrap_reps=20))
    assert all(frame.empty for frame in out.values())
