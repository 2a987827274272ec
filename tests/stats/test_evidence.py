"""Evidence levels and the runs it would take: hand-computed fixtures a reader can check on paper.

t quantiles used below (two-sided 95%): t_{0.975,2} = 4.303, t_{0.975,3} = 3.182, t_{0.975,4} = 2.776,
t_{0.975,6} = 2.447, t_{0.975,7} = 2.365, t_{0.975,14} = 2.145, t_{0.975,16} = 2.120, t_{0.975,17} = 2.110.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from picker.stats import claims
from picker.stats.collect import Collection
from picker.stats.evidence import (Sample, half_width, interval, n_needed, welch, welch_half_width)
from picker.stats.intervals import betting_ci, betting_n_needed
from picker.stats.ingest import CurvePoint, Run
from picker.stats.tables import Settings, selections_table


# ---------------- evidence.py ----------------
def test_within_run_interval_from_a_published_point() -> None:
    # mean 10, std 4 (ddof 0) over 5 episodes: s = 4 sqrt(5/4) = 4.472, s / sqrt(5) = 2.000, half = 2.776 * 2
    s = Sample.from_point(10.0, 4.0, 5)
    assert s.sd == pytest.approx(4 * math.sqrt(5 / 4))
    lo, hi = interval(s)
    assert (lo, hi) == pytest.approx((10 - 2.776 * 2, 10 + 2.776 * 2), abs=1e-3)
    # the same numbers from the episodes themselves, and pooled from two halves
    values = np.array([1.0, 2.0, 4.0, 7.0])
    whole = Sample.of(values)
    assert Sample.from_point(values.mean(), values.std(), 4).sd == pytest.approx(whole.sd)
    pooled = Sample.pooled([Sample.of(values[:1]), Sample.of(values[1:])])
    assert (pooled.mean, pooled.sd, pooled.n) == pytest.approx((whole.mean, whole.sd, whole.n))
    assert math.isnan(interval(Sample.of([5.0]))[0])  # one value: no spread, no interval


def test_welch_interval_by_hand() -> None:
    # means 10 and 7, s = 2 and 2, n = 4 and 4: se = sqrt(1 + 1) = 1.414, df = 2^2 / (1/3 + 1/3) = 6
    diff, lo, hi = welch(Sample(10.0, 2.0, 4), Sample(7.0, 2.0, 4))
    assert diff == 3.0
    assert (lo, hi) == pytest.approx((3 - 2.447 * math.sqrt(2), 3 + 2.447 * math.sqrt(2)), abs=2e-3)


def test_seeds_needed_one_sample_by_hand() -> None:
    # effect 1 from the bound, s = 2: n = 17 gives 2.120 * 2 / sqrt(17) = 1.028 >= 1, n = 18 gives 0.995 < 1
    assert half_width(2.0, 17) == pytest.approx(2.120 * 2 / math.sqrt(17), abs=1e-3)
    assert n_needed(1.0, lambda n: half_width(2.0, n), 1000) == 18
    assert n_needed(1.0, lambda n: half_width(2.0, n), 17) is None  # not affordable below 18
    assert n_needed(0.0, lambda n: half_width(2.0, n), 1000) is None  # on the bound: never decided


def test_seeds_needed_two_samples_by_hand() -> None:
    # s_a = s_b = 2, effect 2, n per sample: df = 2 (n - 1); n = 8: 2.145 * sqrt(8/8) = 2.145 >= 2;
    # n = 9: t_16 = 2.120, 2.120 * sqrt(8/9) = 1.999 < 2
    assert welch_half_width(2.0, 2.0, 8) == pytest.approx(2.145, abs=1e-3)
    assert n_needed(2.0, lambda n: welch_half_width(2.0, 2.0, n), 100) == 9


# ---------------- picker.stats.claims on a hand-made collection ----------------
def _run(term: int, seed: int, final: list[float], greedy: dict[str, float], train: dict[str, float],
         episodes: list[dict[str, int]] | None = None, scenario: str = "differ") -> Run:
    """A picker run with final returns, selection shares (of 1000 greedy / 6000 training env steps)."""
    rows = [{"phase": "train", "step": 6000.0, "member": m, "decisions": f * 6000 / term, "env_steps": f * 6000}
            for m, f in train.items()]
    rows += [{"phase": "final", "step": 6000.0, "member": m, "decisions": f * 1000 / term, "env_steps": f * 1000}
             for m, f in greedy.items()]
    run = Run("pipeline", "Ant", "picker", f"{scenario}/paper/k{term}", scenario=scenario, variant="paper", term=term,
              seed=seed, final_returns=np.array(final), selections=pd.DataFrame(rows))
    run.final_episode_selections = pd.DataFrame(episodes) if episodes else None
    return run


def _differ(n_seeds: int = 3) -> Collection:
    c = Collection()
    c.scenarios["Ant"] = {"differ": {"name": "differ", "rule": "differ", "members": [
        {"name": "a", "mean": 1000.0}, {"name": "b", "mean": 500.0}, {"name": "c", "mean": 250.0}]}}
    greedy = [0.95, 0.97, 0.99]
    train = [0.6, 0.7, 0.8]
    for seed in range(n_seeds):
        g, t = greedy[seed], train[seed]
        # 4 greedy episodes of 250 steps each (seeds 0 and 1 only): a's share 1.0, .96, .92, .92 / .98, .94, .90, .90
        episodes = [{"a": 250 - 10 * min(e, 2) - 5 * seed, "b": 10 * min(e, 2) + 5 * seed, "c": 0}
                    for e in range(4)] if seed < 2 else None
        c.runs.append(_run(6, seed, [1000.0 + seed, 990.0, 1010.0], {"a": g, "b": 1 - g, "c": 0.0},
                           {"a": t, "b": (1 - t) / 2, "c": (1 - t) / 2}, episodes))
        c.runs.append(_run(1, seed, [900.0, 910.0 + seed, 890.0], {"a": 0.5, "b": 0.3, "c": 0.2},
                           {"a": 0.4, "b": 0.3, "c": 0.3}))
    return c


def _claims(c: Collection, role: str = "claim") -> pd.DataFrame:
    """The claims table's rows of ``role`` (claim: one per claim, level and quantity; part; typical)."""
    sel = selections_table(c.runs)
    table = claims.claims_table(c, sel, Settings(), {"differ": "differ"})
    return table[table.role == role]


def test_c3_greedy_share_across_runs_by_hand() -> None:
    table = _claims(_differ())
    c3 = table[table.claim_id == "C3"].set_index(["level", "quantity"])
    # greedy shares 0.95, 0.97, 0.99 lie in [0, 1]: the betting interval, valid at n = 3, is far too wide to
    # clear 0.9 (a t interval would say [0.920, 1.020] and "supported": the defect this replaces)
    row = c3.loc[("across runs", "greedy share")]
    assert row.measurement == pytest.approx(0.97) and row.method == "betting CI"
    assert (row.ci_low, row.ci_high) == pytest.approx(betting_ci([0.95, 0.97, 0.99]))
    assert 0.0 <= row.ci_low < 0.9 and row.ci_high == 1.0
    assert row.verdict == "inconclusive" and not bool(row.headline) and row.n == 3  # the headline: typical run
    # runs like these would need 66 seeds to clear 0.9 (betting_n_needed with max 200): more than the 50 affordable
    assert betting_n_needed([0.95, 0.97, 0.99], (0, 1), lambda lo, hi: lo > 0.9, 200) == 66
    assert math.isnan(row.n_needed) and "no affordable number of seeds (<= 50)" in row.needed
    # training shares 0.6, 0.7, 0.8: every run below 0.9; runs like these decide "not supported" at some n
    row = c3.loc[("across runs", "training share")]
    assert row.verdict == "inconclusive" and not bool(row.headline)
    assert row.n_needed == betting_n_needed([0.6, 0.7, 0.8], (0, 1), lambda lo, hi: hi <= 0.9, 50)
    assert "(not supported)" in row.needed
    # training counts get no within-run interval; greedy episodes do
    row = c3.loc[("within run", "training share")]
    assert math.isnan(row.ci_low) and "not independent samples" in row.needed
    row = c3.loc[("within run", "greedy share")]
    shares = [1.0, .96, .92, .92, .98, .94, .90, .90]  # the recorded episodes of the two runs, pooled
    assert row.n == 8 and row.measurement == pytest.approx(np.mean(shares))
    # pooled over 2 runs whose means differ: Hoeffding, mean +- sqrt(log(2 / 0.05) / (2 * 8)) = 0.94 +- 0.480
    assert row.method == "Hoeffding" and "Hoeffding interval over 8" in row.detail
    assert (row.ci_low, row.ci_high) == pytest.approx((0.94 - math.sqrt(math.log(40) / 16), 1.0))
    assert "epsilon-greedy exploration" in c3.loc[("across runs", "greedy share")].detail


def test_c3_typical_run_is_the_headline() -> None:
    # 3 of 3 seeds above 0.9: the one-sided exact sign test's p = 1/8 > 0.05; 5 of 5 (p = 1/32) is the first
    # count that decides, so 2 more agreeing seeds would
    typical = _claims(_differ(), "typical")
    row = typical[(typical.claim_id == "C3") & (typical.quantity == "greedy share, typical run")].iloc[0]
    assert row.measurement == 1.0 and row.method == "sign test (exact)" and bool(row.headline)
    assert row.ci_low == pytest.approx(0.5, abs=1e-6) and row.ci_low < 0.5 and row.verdict == "inconclusive"
    assert row.n_needed == 5 and row.needed.startswith("+2 agreeing seeds")
    assert row["mean"] == pytest.approx(0.97) and "most runs pick a more than 90%" in row.question


def test_headline_is_within_run_with_one_seed() -> None:
    table = _claims(_differ(n_seeds=1), "typical")
    head = table[table.headline]
    assert set(head.level) == {"within run"}
    assert head.groupby("claim_id").size().max() == 1  # one headline per claim
    c1 = table[(table.claim_id == "C1")].set_index("level")
    # across runs: 1 of 1 seed (outside +-20%) decides nothing; 5 more that agree would (6 of 6 at alpha / 2 terms)
    assert c1.loc["across runs", "verdict"] == "inconclusive" and c1.loc["across runs", "n_needed"] == 6
    # within run: the one run's 3 episodes per term, every one outside +-20% of the members' average 583.3
    # (900-1010 / 583.3 = 1.5-1.7): 3 of 3 not within at alpha / 2 terms = 0.025 needs 6 of 6 (1/64)
    within = c1.loc["within run"]
    assert within.measurement == 0.0 and within.verdict == "inconclusive" and within.n_needed == 6
    assert within.needed.startswith("+3 episodes not beyond the bound (k1) would decide it: not supported at 6")


def test_what_decides_a_claim_over_terms() -> None:
    # the mean rows of shares within run (Hoeffding, valid at every n): half-width sqrt(log(2 / 0.05) / (2 n))
    from picker.stats.intervals import HOEFFDING, hoeffding_half_width

    bound = claims.Bound("above", low=0.5)

    def part(label: str, est: float) -> claims.Part:
        h = hoeffding_half_width(3)
        return claims.judge(label, est, est - h, est + h, 3, bound, hoeffding_half_width, 50, HOEFFDING)

    parts = [part("k3", 0.7), part("k6", 0.8)]
    assert [p.verdict for p in parts] == ["inconclusive", "inconclusive"]
    # margin 0.2 clears from n = 47 (3.689 / (2 x 0.04) = 46.1), margin 0.3 from 21 (3.689 / 0.18 = 20.5)
    assert hoeffding_half_width(47) < 0.2 <= hoeffding_half_width(46) and parts[0].needed == 47
    assert hoeffding_half_width(21) < 0.3 <= hoeffding_half_width(20) and parts[1].needed == 21
    # every part on the claim's side: decided when the slowest one clears its bound
    n, words = claims.what_decides(parts, "episodes", 50)
    assert n == 47 and words == "47 episodes would decide it (supported) at the observed spread"
    # a part on the wrong side decides the claim alone, at its own n
    against = part("k9", 0.2)
    n, words = claims.what_decides(parts + [against], "episodes", 50)
    assert n == against.needed == 21 and "(not supported" in words
    # an effect on the bound: no affordable number decides it
    n, words = claims.what_decides([part("k12", 0.51)], "episodes", 50)
    assert math.isnan(n) and "no affordable number of episodes (<= 50)" in words and "within 0.01" in words


def test_paper_published_point_c1_within_run_by_hand() -> None:
    """differ k6: 2031.1 +- 6.5 (ddof 0, 5 episodes) against the members' average (2024 + 1000 + 557) / 3 = 1193.67."""
    c = Collection()
    c.scenarios["Ant"] = {"differ": {"name": "differ", "rule": "differ", "members": [
        {"name": "ppo", "mean": 2024.0}, {"name": "trpo", "mean": 1000.0}, {"name": "sac", "mean": 557.0}]}}
    c.runs.append(Run("paper", "Ant", "picker", "differ/original/k6", scenario="differ", variant="original", term=6,
                      seed=0, curve=[CurvePoint(200_000, 0, 2031.1, 6.5, 5)]))
    table = claims.claims_table(c, selections_table(c.runs), Settings(), {})
    row = table[(table.claim_id == "C1") & (table.level == "within run") & (table.role == "typical")].iloc[0]
    base = (2024 + 1000 + 557) / 3
    ratio, sd = 1 + (2031.1 - base) / base, 6.5 / base  # 1.702, 0.0054
    assert row["mean"] == pytest.approx(ratio)
    # Cantelli on the 5 episodes themselves: at most 5 sd^2 / (sd^2 + (ratio - 1.2)^2) < 1 of them at or below 1.2,
    # so all 5 lie above 1.2: 0 of 5 within, and 5 of 5 not within has p = 1/32 <= 0.05: not supported
    assert claims.count_bounds(ratio, sd, 5, claims.Bound("within", 0.8, 1.2)) == (0, 0)
    assert row.measurement == 0.0 and row.verdict == "not supported" and bool(row.headline)
    assert row.method == "sign test (exact)"
    # a point whose spread allows some episodes inside: mean 1.3, sd 0.2 -> at most 5 x 0.04 / (0.04 + 0.01) = 4
    # at or below 1.2, so between 0 and 4 of 5 within; at least 1 outside: no verdict either way
    assert claims.count_bounds(1.3, 0.2, 5, claims.Bound("within", 0.8, 1.2)) == (0, 4)


def test_c2_evenness_is_judged_per_run_on_its_most_picked_member() -> None:
    """Seeds that each favour a different member are not "even": C2 takes each run's own largest share."""
    c = _differ()
    c.runs = [r for r in c.runs if r.term == 6]
    favourites = [{"a": 0.9, "b": 0.05, "c": 0.05}, {"a": 0.1, "b": 0.8, "c": 0.1}, {"a": 0.05, "b": 0.1, "c": 0.85}]
    for seed, greedy in enumerate(favourites):
        c.runs.append(_run(1, seed, [900.0, 910.0 + seed, 890.0], greedy, {"a": 0.4, "b": 0.3, "c": 0.3}))
    row = _claims(c).set_index(["claim_id", "level", "quantity"]).loc[("C2", "across runs", "greedy share")]
    # shares 0.9, 0.8, 0.85 (a mean share per member would be 0.35 / 0.32 / 0.33: "even")
    assert row.measurement == pytest.approx(0.85)
    assert (row.ci_low, row.ci_high) == pytest.approx(betting_ci([0.9, 0.8, 0.85]))
    # a t interval would put it wholly above 1/3 + 0.2; on 3 runs the valid interval still reaches below it
    assert row.ci_low < 1 / 3 + 0.2 and row.verdict == "inconclusive"
    assert "a in 1, b in 1, c in 1" in row.detail


def test_train_longer_when_the_curve_still_rises() -> None:
    # two curve seeds, points every 1000 steps to 10000; the last 20% is steps 8000..10000 (3 points each).
    # Rising: mean = step / 100 + seed: slope exactly 100 per 10k steps, residuals 0 -> [100, 100]
    def run(seed: int, rise: bool) -> Run:
        points = [CurvePoint(step, i, (step / 100 if rise else 50.0) + seed + (i % 2), 1.0, 5)
                  for i, step in enumerate(range(0, 10_001, 1000))]
        return Run("pipeline", "Ant", "picker", "differ/paper/k6", scenario="differ", variant="paper", term=6,
                   seed=seed, curve=points)

    slope, low, high, points = claims.late_slope([run(0, True), run(1, True)], 0.95)
    assert points == 6 and slope == pytest.approx(100.0) and low > 0
    note = claims.rising_note({6: [run(0, True), run(1, True)]}, [6], 0.95)
    assert note.startswith("train longer (the curve still rises: k6 slope 100")
    # a flat curve (alternating +-0.5 around 50): its slope interval straddles 0 -> nothing to say
    assert claims.rising_note({6: [run(0, False), run(1, False)]}, [6], 0.95) == ""
    assert claims.late_slope([Run("pipeline", "Ant", "picker", "x", term=6, seed=0)], 0.95) is None


def test_cost_of_one_more_seed_counts_what_the_claim_uses() -> None:
    c = _differ()
    for run in c.runs:  # k6 runs: 20 s training + 5 s final evaluation; k1: 40 + 5 (curve time is not counted)
        run.phase_seconds = {"train": 20.0 if run.term == 6 else 40.0, "curve_eval": 99.0, "final_eval": 5.0}
    table = _claims(c)
    c3 = table[(table.claim_id == "C3") & (table.level == "across runs")].iloc[0]
    assert c3.configurations == 1 and c3.seed_cost_seconds == pytest.approx(25.0)  # C3 uses differ k6 alone
    c1 = table[(table.claim_id == "C1") & (table.level == "across runs")].iloc[0]
    assert c1.configurations == 2 and c1.seed_cost_seconds == pytest.approx(25.0 + 45.0)  # every term
