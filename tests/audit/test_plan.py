"""The claims audit over picker seeds (picker/stats/audit.py): one look for a fixed design; waves for a
sequential one, taken in order, running only what an open claim needs, with verdicts frozen where decided.

The fixture is a "differ" scenario (members a 1000, b 500, c 250: scenario base 583.3) with pickers at
terms 1 and 6 on seeds 0..15, all present: the audit must count a later wave's run only for the
configurations that wave planned, as the DAG would have run them.
- k6 pickers pick a in a share 0.5 + 0.01 * (seed % 3) of greedy steps: C3 (above 0.9) fails in every seed, so it
  is not supported at the first look whose boundary 6 of 6 can reach (the group-sequential sign test over the looks
  4, 6, ..., 14 at alpha 0.05: none at 4, then 6 of 6, 7 of 8, 9 of 10, 10 of 12, 12 of 14).
- k1 pickers pick evenly (0.34 / 0.33 / 0.33) but for seeds 1 and 5, which pick a 0.8: C2 (at most 1/3 + 0.2) holds
  in 4 of 6, 6 of 8, 8 of 10 and 10 of 12 seeds: supported at 12.
- returns 583.3 + 5 * (seed % 4 - 1.5), but seed 4 collapses to 150 at both terms: C1 (within +-20% of the base)
  holds in 5 of 6 seeds, then 7 of 8: supported at 8.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from picker.config import Audit
from picker.stats import audit as audit_mod
from picker.stats import claims
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.intervals import betting_cs
from picker.stats.tables import Settings, selections_table

BASE = (1000 + 500 + 250) / 3


def _picker(term: int, seed: int, share_a: float) -> Run:
    rest = (1 - share_a) / 2
    greedy = {"a": share_a, "b": rest, "c": rest}
    rows = [{"phase": phase, "step": 6000.0, "member": m, "decisions": f * 1000 / term, "env_steps": f * 1000}
            for phase in ("train", "final") for m, f in greedy.items()]
    ret = 150.0 if seed == 4 else BASE + 5 * (seed % 4 - 1.5)
    return Run("pipeline", "Ant", "picker", f"differ/paper/k{term}", scenario="differ", variant="paper", term=term,
               seed=seed, final_returns=np.array([ret - 1, ret, ret + 1]), selections=pd.DataFrame(rows))


def _collection(seeds=range(16)) -> Collection:
    c = Collection()
    c.scenarios["Ant"] = {"differ": {"name": "differ", "rule": "differ", "members": [
        {"name": "a", "mean": 1000.0}, {"name": "b", "mean": 500.0}, {"name": "c", "mean": 250.0}]}}
    for seed in seeds:
        c.runs.append(_picker(6, seed, 0.5 + 0.01 * (seed % 3)))
        c.runs.append(_picker(1, seed, 0.8 if seed in (1, 5) else 0.34))
    return c


def _audit(plan: Audit, c: Collection | None = None, cost=None, base: float = math.nan, upto=None):
    c = c or _collection()
    return audit_mod.audit(c, selections_table(c.runs), Settings(), {"differ": "differ"}, None, plan, (0, 1, 2, 3),
                           cost, base, upto)


def _headline(result, cid: str) -> pd.Series:
    t = result.claims
    return t[(t.claim_id == cid) & t.headline].iloc[0]


SEQUENTIAL = Audit(sequential=True, wave=2, max_seeds=14, max_cpu_hours=100.0)


def test_fixed_design_is_one_look_at_the_first_wave() -> None:
    fixed = Audit(sequential=False, wave=2, max_seeds=12, max_cpu_hours=1.0)
    c = _collection(range(4))
    result = _audit(fixed, c)
    assert list(result.waves.wave) == [0] and result.waves.seeds.iloc[0] == "0 1 2 3"
    assert result.next_files == [] and result.stop.startswith("fixed design")
    direct = claims.claims_table(c, selections_table(c.runs), Settings(), {"differ": "differ"})
    pd.testing.assert_frame_equal(result.claims.reset_index(drop=True), direct.reset_index(drop=True))
    assert set(direct.method) >= {"betting CI", "sign test (exact)", "no valid interval for the mean"}


def test_planned_looks_and_seed_order() -> None:
    assert SEQUENTIAL.looks((0, 1, 2, 3)) == (4, 6, 8, 10, 12, 14)
    assert SEQUENTIAL.seeds((0, 1, 2, 3)) == tuple(range(14))
    assert Audit(True, 3, 9, 1.0).looks((100, 101, 102, 103)) == (4, 7, 9)  # the last wave is cut at max_seeds
    assert Audit(True, 3, 9, 1.0).seeds((100, 101, 102, 103)) == tuple(range(100, 109))


def test_sequential_waves_decide_in_order_and_freeze_verdicts() -> None:
    result = _audit(SEQUENTIAL)
    waves = result.waves.set_index("wave")
    # seeds are always the first n in order; each wave adds the next two
    assert [waves.loc[k, "seeds"] for k in waves.index] == [" ".join(map(str, range(n))) for n in (4, 6, 8, 10, 12)]
    # C3 is decided (not supported) at 6 of 6, C1 at 7 of 8, C2 at 10 of 12
    decided = {cid: (row.verdict, int(row.wave), int(row.n)) for cid in ("C1", "C2", "C3")
               for row in [_headline(result, cid)]}
    assert decided == {"C3": ("not supported", 1, 6), "C1": ("supported", 2, 8), "C2": ("supported", 4, 12)}
    assert waves.loc[4, "stop"] == "every claim decided" and result.next_files == []
    assert [waves.loc[k, "decided"] for k in (1, 2, 4)] == [f"{cid} Ant/differ/paper" for cid in ("C3", "C1", "C2")]
    assert _headline(result, "C1").method == "sign test (exact, group-sequential)"
    assert _headline(result, "C1").quantity == "final return, typical run"
    # the shares' mean keeps the betting confidence sequence (valid at every look), on a row of its own
    c3 = result.claims[(result.claims.claim_id == "C3") & (result.claims.role == "claim")
                       & (result.claims.level == "across runs") & (result.claims.quantity == "greedy share")].iloc[0]
    assert c3.method == "betting CS"
    shares = [0.5 + 0.01 * (seed % 3) for seed in range(6)]
    assert (c3.ci_low, c3.ci_high) == pytest.approx(tuple(betting_cs(shares)[-1]))
    # every row of a claim (its parts and typical rows too) comes from the look that decided it
    rows = result.claims[result.claims.claim_id == "C3"]
    assert set(rows.wave) == {1} and len(rows) > 1


def test_a_wave_runs_only_what_open_claims_use() -> None:
    # after the look at 4 seeds nothing is decided; C1 (every term), C2 (k1) and C3 (k6) are pursued: both terms run
    first = _audit(SEQUENTIAL, upto=0)
    assert first.next_seeds == [4, 5] and first.stop == ""
    assert {f.rsplit("/seed", 1)[0] for f in first.next_files} == {"results/Ant/pickers/differ/paper/k1",
                                                                 "results/Ant/pickers/differ/paper/k6"}
    # after the look at 8 seeds C1 and C3 are decided: only C2's k1 pickers run on
    third = _audit(SEQUENTIAL, upto=2)
    assert third.next_files == ["results/Ant/pickers/differ/paper/k1/seed8/final.json",
                                "results/Ant/pickers/differ/paper/k1/seed9/final.json"]
    # a claim no affordable wave decides is not pursued: with max_seeds 6, C2 at 3 of 4 could reach at most 5 of 6
    result = _audit(Audit(sequential=True, wave=2, max_seeds=6, max_cpu_hours=100.0))
    c2 = _headline(result, "C2")
    assert c2.verdict == "inconclusive" and int(c2.wave) == 0
    assert "not pursued after wave 0: no number of seeds within audit.max_seeds = 6" in c2.needed


def test_later_runs_of_configurations_not_planned_are_ignored() -> None:
    # the k6 runs of seeds 8-13 exist in the collection, but after the look at 8 only k1 was planned:
    # C1 and C3 keep their earlier rows, and no k6 run past seed 7 enters any look
    result = _audit(SEQUENTIAL)
    assert int(_headline(result, "C3").n) == 6 and int(_headline(result, "C1").n) == 8
    assert result.waves.set_index("wave").loc[3, "runs"] == 2  # wave 3: k1 at seeds 8 and 9 only
    # a planned wave whose results are missing ends the looks there (the stats stage then refuses to finish)
    c = _collection(range(10))
    partial = _audit(SEQUENTIAL, c)
    assert list(partial.waves.wave) == [0, 1, 2, 3] and partial.next_seeds == [10, 11]


def test_cpu_cap_stops_before_a_wave_that_would_pass_it() -> None:
    cost = lambda kind, fields: 100.0  # noqa: E731 (each job 100 s)
    capped = Audit(sequential=True, wave=2, max_seeds=14, max_cpu_hours=1.0)
    result = _audit(capped, cost=cost, base=3000.0)  # 2 configs x 2 seeds x 100 s = 400 s per wave
    waves = result.waves
    assert list(waves.planned_cpu_total) == [3000.0, 3400.0]
    assert "audit.max_cpu_hours = 1 reached" in waves.stop.iloc[-1] and result.next_files == []
    assert "the audit stopped: audit.max_cpu_hours" in _headline(result, "C1").needed
    assert "(0.111 CPU-h planned) would take the run to 1.056 CPU-h" in waves.stop.iloc[-1]
    decided = result.claims[result.claims.verdict != "inconclusive"]
    assert not decided.empty, "no decided row: the next check would prove nothing"
    assert not decided.needed.fillna("").str.contains("the audit stopped").any()


def test_the_same_results_give_the_same_waves() -> None:
    a, b = _audit(SEQUENTIAL), _audit(SEQUENTIAL)
    pd.testing.assert_frame_equal(a.waves, b.waves)
    pd.testing.assert_frame_equal(a.claims, b.claims)


@pytest.mark.parametrize("picker_seeds, audit, message", [
    ([0, 2, 3], {"sequential": True}, "picker.seeds is [0, 2, 3]; a sequential audit (audit.sequential: true) takes "
                                      "seeds in order"),
    ([5], {"sequential": True}, "needs a first wave of at least 2 seeds, e.g. [5, 6]"),
    ([0, 1, 2, 3], {"sequential": True, "max_seeds": 3}, "audit.max_seeds is 3, fewer than the 4 seeds of the first wave"),
    ([0, 1], {"sequential": True, "wave": 0}, "audit.wave: 0 is less than the minimum of 1"),
    ([0, 1], {"sequential": "yes"}, "audit.sequential: 'yes' is not of type 'boolean'"),
])
def test_bad_audit_settings_are_refused_before_any_job(picker_seeds, audit, message) -> None:
    import yaml

    from picker.config import ConfigError, load_config

    with open("config/smoke.yaml") as handle:
        config = yaml.safe_load(handle)
    config["picker"]["seeds"] = picker_seeds
    config["audit"] = audit
    with pytest.raises(ConfigError) as err:
        load_config(config)
    assert message in str(err.value)


def test_a_fixed_design_accepts_any_seeds() -> None:
    import yaml

    from picker.config import load_config

    with open("config/smoke.yaml") as handle:
        config = yaml.safe_load(handle)
    config["picker"]["seeds"] = [0, 7]
    typed = load_config(config)
    assert not typed.audit.sequential and typed.audit.looks(typed.picker_seeds) == (2,)
    assert typed.audit.seeds(typed.picker_seeds) == (0, 7)


def _two_tasks() -> Collection:
    """The fixture on two tasks, "Ant" and "Hop", with the same runs."""
    c = _collection()
    hop = [dataclasses.replace(r, env="Hop") for r in c.runs]
    c.runs.extend(hop)
    c.scenarios["Hop"] = c.scenarios["Ant"]
    return c


def test_across_tasks_a_claim_decided_at_alpha_stays_open_until_alpha_over_t() -> None:
    from picker.stats.claims.across import across_tasks_table, task_headlines

    c = _two_tasks()
    looks = replace(Settings(), looks=SEQUENTIAL.looks((0, 1, 2, 3)))
    alone, result = (audit_mod.audit(c, selections_table(c.runs), Settings(), {"differ": "differ"}, None, SEQUENTIAL,
                                     (0, 1, 2, 3), tasks=tasks) for tasks in ((), ("Ant", "Hop")))
    # one task at a time: C1 frozen at 7 of 8 (wave 2), C2 at 10 of 12 (wave 4), C3 at 6 of 6 not beyond (wave 1)
    def frozen(r) -> dict[str, tuple[int, int]]:  # claim -> (the wave, the seeds) of its headline
        return {cid: (int(_headline(r, cid).wave), int(_headline(r, cid).n)) for cid in ("C1", "C2", "C3")}

    assert frozen(alone) == {"C1": (2, 8), "C2": (4, 12), "C3": (1, 6)}
    # over two tasks, C1 and C2 are kept open until alpha / 2 (9 of 10, 12 of 14); C3's 6 of 6 is already there
    assert frozen(result) == {"C1": (3, 10), "C2": (5, 14), "C3": (1, 6)}
    waves = result.waves.set_index("wave")
    assert "C1 Ant/differ/paper (decided at alpha, open at alpha / 2 across tasks)" in waves.loc[2, "pursued"]
    assert waves.loc[5, "stop"] == "every claim decided"
    for claims_table, supported in ((alone.claims, "inconclusive"), (result.claims, "supported")):
        heads = task_headlines(claims_table, looks)
        assert {heads[(cid, "differ", "paper")]["Ant"].at(0.05 / 2) for cid in ("C1", "C2")} == {supported}
        # "on at least one task" needs a task supported at alpha / T: only the audit that kept them open answers it
        across = across_tasks_table(claims_table, looks, ("Ant", "Hop")).set_index("claim_id")
        assert list(across.loc[["C1", "C2"], "at_least_one_task"]) == [supported] * 2
    # one task: nothing changes (T = 1, alpha / T = alpha)
    single = audit_mod.audit(_collection(), selections_table(_collection().runs), Settings(), {"differ": "differ"}, None,
                             SEQUENTIAL, (0, 1, 2, 3), tasks=("Ant",))
    pd.testing.assert_frame_equal(single.claims, _audit(SEQUENTIAL).claims)


def _member_sets(names: list[str], envs: tuple[str, ...] = ("Ant",), terms: tuple[int, ...] = (1, 6)) -> Collection:
    """The fixture's runs at ``terms`` on each of the member sets ``names`` of its "differ" scenario (as
    ``scenarios.per_seed`` names them: "differ-s0", ...), on each of ``envs``: the same runs in every set."""
    base = _collection()
    c = Collection()
    for env in envs:
        for name in names:
            c.scenarios.setdefault(env, {})[name] = dict(base.scenarios["Ant"]["differ"], name=name)
            c.runs.extend(dataclasses.replace(r, env=env, scenario=name, label=r.label.replace("differ", name))
                          for r in base.runs if r.term in terms)
    return c


def _frozen_on(result, env: str, scenario: str) -> dict[str, tuple[int, int]]:
    """claim -> (the wave, the seeds) of its headline on ``env``'s member set ``scenario``."""
    t = result.claims
    heads = t[t.headline & (t.env == env) & (t.scenario == scenario)].set_index("claim_id")
    return {cid: (int(heads.loc[cid, "wave"]), int(heads.loc[cid, "n"])) for cid in heads.index}


def test_across_member_sets_a_claim_decided_at_alpha_stays_open_until_alpha_over_s() -> None:
    from picker.stats.claims.across import across_sets_table

    names = ["differ-s0", "differ-s1"]
    c = _member_sets(names)
    rules = {name: "differ" for name in names}
    alone, result = (audit_mod.audit(c, selections_table(c.runs), Settings(), rules, None, SEQUENTIAL, (0, 1, 2, 3),
                                     sets=sets) for sets in (None, {"differ": names}))
    # each set alone freezes as the fixture does on one scenario; over S = 2 sets, C1 and C2 are kept open until
    # alpha / 2 (9 of 10, 12 of 14), as across two tasks; C3's 6 of 6 is already there
    for name in names:
        assert _frozen_on(alone, "Ant", name) == {"C1": (2, 8), "C2": (4, 12), "C3": (1, 6)}
        assert _frozen_on(result, "Ant", name) == {"C1": (3, 10), "C2": (5, 14), "C3": (1, 6)}
    waves = result.waves.set_index("wave")
    assert "C1 Ant/differ-s1/paper (decided at alpha, open at alpha / 2 across member sets)" in waves.loc[2, "pursued"]
    assert waves.loc[5, "stop"] == "every claim decided"
    looks = replace(Settings(), looks=SEQUENTIAL.looks((0, 1, 2, 3)))
    for claims_table, supported in ((alone.claims, "inconclusive"), (result.claims, "supported")):
        # "on at least one member set" needs a set supported at alpha / S: only the audit that kept them open answers
        across = across_sets_table(claims_table, looks, {"differ": names}).set_index("claim_id")
        assert list(across.loc[["C1", "C2"], "at_least_one_set"]) == [supported] * 2
        assert list(across.loc[["C1", "C2"], "every_set"]) == ["supported"] * 2
    # a family of one member set: nothing changes (S = 1, alpha / S = alpha)
    single = audit_mod.audit(_collection(), selections_table(_collection().runs), Settings(), {"differ": "differ"},
                             None, SEQUENTIAL, (0, 1, 2, 3), sets={"differ": ["differ"]})
    reference = _audit(SEQUENTIAL)
    pd.testing.assert_frame_equal(single.claims, reference.claims)
    pd.testing.assert_frame_equal(single.waves, reference.waves)


def test_with_tasks_and_member_sets_a_claim_stays_open_while_any_question_could_gain() -> None:
    from picker.stats.claims.across import SETS, TASKS, across_sets_table, across_tasks_sets_table, across_tasks_table

    # two tasks of three member sets each, k6 pickers only (C1 and C3), the audit to 12 seeds: C1, decided at alpha
    # at 7 of 8, could reach alpha / 2 (T = 2 tasks: 9 of 10) and alpha / 6 (N = 6 (task, member set) pairs: 11 of
    # 12) but not alpha / 3 (S = 3 sets) by 12 agreeing seeds (the group-sequential boundaries at alpha / 3 spend on
    # the earlier looks what alpha / 6's cannot, so 11 of 12 decides at alpha / 6 and not at alpha / 3), so it is
    # kept open for the tasks' and the pairs' questions and closes at 12; C3 (decided at 6) is kept open to alpha / 6
    names, envs = ["differ-s0", "differ-s1", "differ-s2"], ("Ant", "Hop")
    c = _member_sets(names, envs, terms=(6,))
    plan = Audit(sequential=True, wave=2, max_seeds=12, max_cpu_hours=100.0)
    result = audit_mod.audit(c, selections_table(c.runs), Settings(), {name: "differ" for name in names}, None, plan,
                             (0, 1, 2, 3), tasks=envs, sets={"differ": names})
    for env in envs:
        for name in names:
            assert _frozen_on(result, env, name) == {"C1": (4, 12), "C3": (2, 8)}
    pursued = result.waves.set_index("wave").loc[2, "pursued"]
    assert ("C1 Hop/differ-s2/paper (decided at alpha, open at alpha / 2 across tasks and alpha / 6 across "
            "(task, member set) pairs)") in pursued
    assert "across member sets" not in pursued
    looks = replace(Settings(), looks=plan.looks((0, 1, 2, 3)))
    tasks = across_tasks_table(result.claims, looks, envs).set_index(["claim_id", "scenario"])
    assert tasks.loc[("C1", "differ-s0"), "at_least_one_task"] == "supported"
    sets = across_sets_table(result.claims, looks, {"differ": names}).set_index(["claim_id", "env"])
    assert sets.loc[("C1", "Ant"), "at_least_one_set"] == "inconclusive"  # alpha / 3 was out of reach
    assert sets.loc[("C1", "Ant"), "every_set"] == "supported"
    pairs = across_tasks_sets_table(result.claims, looks, envs, {"differ": names}).set_index("claim_id")
    assert pairs.loc["C1", "at_least_one_task_set"] == "supported"
    # a claim open for both questions is named with both levels, tasks first
    key = ("C1", "Ant", "differ-s0", "paper")
    assert audit_mod._label(key, {key: ((TASKS, 2), (SETS, 3))}) == (
        "C1 Ant/differ-s0/paper (decided at alpha, open at alpha / 2 across tasks and alpha / 3 across member sets)")
