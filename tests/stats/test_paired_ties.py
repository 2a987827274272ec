"""A paired difference of rounding size is a tie: a picker that played one member on every step scores that member's
returns summed in another order, and "most runs beat the member" must not count the rounding as wins (the default
run of 2026-12-24 counted 4 of 5 seeds "beating" PPO at every term, 3 of them by +1e-13 alone)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from picker.stats import claims
from picker.stats.claims import Bound, paired_values
from picker.stats.claims.values import TIE_RELATIVE, tie_to_zero
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.tables import Settings, selections_table

from test_coverage import ALPHA, ties

TERMS = (3, 6, 9)


def _resummed(returns: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Each episode's return as 1000 per-step rewards summed in a shuffled order: equal up to rounding only."""
    out = []
    for total in returns:
        steps = np.full(1000, total / 1000) + rng.normal(0, 0.3, 1000)
        steps -= (steps.sum() - total) / 1000
        out.append(float(sum(rng.permutation(steps).tolist())))
    return np.array(out)


def _run(kind: str, seed: int, returns, **keys) -> Run:
    return Run("pipeline", "Ant", kind, f"similar/{kind}", scenario="similar", seed=seed,
               final_returns=np.asarray(returns, dtype=float), **keys)


def test_a_rounding_difference_is_exactly_zero_and_a_real_one_is_kept() -> None:
    rng = np.random.default_rng(0)
    member = rng.normal(800, 50, 10)
    same = _resummed(member, rng)
    assert not np.array_equal(same, member) and np.max(np.abs(same - member)) < 1e-9  # rounding, not equality
    assert np.all(tie_to_zero(same, member) == 0.0)
    assert tie_to_zero(float(same.mean()), float(member.mean())) == 0.0
    real = member + 1e-3  # a thousandth of a reward more per episode: ~1e-6 of the return
    assert np.all(tie_to_zero(real, member) > 0) and tie_to_zero(float(real.mean()), float(member.mean())) > 0
    # the edge itself: just inside TIE_RELATIVE is a tie, just outside is not
    assert tie_to_zero(1.0 + 1.9 * TIE_RELATIVE, 1.0) == 0.0 and tie_to_zero(1.0 + 2.1 * TIE_RELATIVE, 1.0) > 0
    assert tie_to_zero(0.0, 0.0) == 0.0 and tie_to_zero(5.0, 0.0) == 5.0  # against 0, only 0 is a tie


def test_paired_values_turn_a_picker_that_played_one_member_into_ties() -> None:
    rng = np.random.default_rng(1)
    seeds = range(5)
    member = {s: rng.normal(800, 50, 10) for s in seeds}
    picker = [_run("picker", s, _resummed(member[s], rng), term=6) for s in seeds]
    baseline = [_run("member", s, member[s], member="ppo") for s in seeds]
    v = paired_values([picker], [baseline])
    assert all(x == 0.0 for x in v.seeds.values()) and np.all(v.episodes == 0.0)
    hits = claims.parts.beyond(v.across(), Bound("above", low=0.0))
    assert not hits.any()


def _similar(picker_returns, member_returns, seeds: int) -> Collection:
    """A similar scenario of members ppo (the best, 800) and trpo (790), picker seeds 0..seeds-1 at terms 3, 6, 9,
    each with its ppo and trpo baselines; ``picker_returns(seed, term, ppo)`` gives the picker's final returns."""
    c = Collection()
    c.scenarios["Ant"] = {"similar": {"name": "similar", "rule": "similar", "members": [
        {"name": "ppo", "mean": 800.0}, {"name": "trpo", "mean": 790.0}]}}
    for seed in range(seeds):
        ppo = member_returns(seed)
        c.runs.append(_run("member", seed, ppo, member="ppo"))
        c.runs.append(_run("member", seed, ppo - 10.0, member="trpo"))
        for term in TERMS:
            c.runs.append(_run("picker", seed, picker_returns(seed, term, ppo), variant="paper", term=term))
    return c


def _c4(c: Collection):
    table = claims.claims_table(c, selections_table(c.runs), Settings(), {"similar": "similar"})
    rows = table[(table.claim_id == "C4") & (table.level == "across runs") & table.headline]
    assert len(rows) == 1, table[table.claim_id == "C4"]
    return rows.iloc[0]


def test_c4_does_not_count_a_picker_that_played_ppo_alone_as_beating_ppo() -> None:
    rng = np.random.default_rng(2)
    members = {s: rng.normal(800, 50, 10) for s in range(12)}
    same = _c4(_similar(lambda s, t, ppo: _resummed(ppo, rng), members.__getitem__, 12))
    assert same.verdict == "not supported", same  # 12 ties of 12: none beyond 0
    # the power side, so the test can fail the other way: a picker 5 above ppo on every episode is supported
    better = _c4(_similar(lambda s, t, ppo: ppo + 5.0, members.__getitem__, 12))
    assert better.verdict == "supported", better


@pytest.mark.parametrize("n", [4, 5, 8, 12])
def test_the_sign_test_holds_its_level_on_ties_that_carry_rounding(n: int) -> None:
    # the coverage suite's ties shape (half the runs exactly at the bound), but the tied half reached as a paired
    # difference of a return and the same return one or two ulps up, as the default run's seeds 2-4 were (+1.1e-13
    # to +2.3e-13 on returns near 800, whose ulp is 1.1e-13): without the tie rule every tie lands above 0, 80% of
    # the runs "beat the member", and "most runs beat the member" is wrongly supported nearly always
    rng = np.random.default_rng(40 + n)
    sims = 300
    supported = 0
    for _ in range(sims):
        draws = ties(rng, (n,))  # 42 (the tie), 700 or 900
        member = rng.normal(800, 30, (n, 10))
        # a picker that ties (played the member) on the 42s, and is 5 above or 5 below it otherwise
        up = [np.nextafter(np.nextafter(m, np.inf), np.inf) if rng.random() < 0.5 else np.nextafter(m, np.inf)
              for m in member]
        picker = [u if d == 42.0 else m + (5.0 if d == 900.0 else -5.0) for d, m, u in zip(draws, member, up)]
        v = paired_values([[_run("picker", s, p, term=6) for s, p in enumerate(picker)]],
                          [[_run("member", s, m, member="ppo") for s, m in enumerate(member)]])
        part = claims.sign_parts("x", v.across(), Bound("above", low=0.0), Settings(), 1)[0]
        supported += part.verdict == "supported"
    # P(beyond 0) = 0.3 < 1/2: "supported" is an error, at most alpha (plus three standard errors of the simulation)
    assert supported / sims <= ALPHA + 3 * math.sqrt(ALPHA * (1 - ALPHA) / sims), supported
