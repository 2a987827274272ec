"""Claims C6-C8 (the paper's proposed next experiments) on hand-made collections whose numbers a reader can check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from picker.stats import claims
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.intervals import betting_ci
from picker.stats.tables import Settings, selections_table

VARIANTS = {"paper": {"update": "paper", "observe": "current"}, "original": {"update": "paper", "observe": "reset"}}


def _final(kind: str, scenario: str, seed: int, returns: list[float], **keys) -> Run:
    return Run("pipeline", "Ant", kind, f"{scenario}/{kind}", scenario=scenario, seed=seed,
               final_returns=np.array(returns, dtype=float), **keys)


def _switching(picker_level: float, oracle_level: float, reset_level: float | None = None, seeds: int = 10) -> Collection:
    """``seeds`` seeds (10: the fewest at which a Welch interval is valid) of: the picker (paper variant, k1), two
    members, the oracle; returns level + (-10, 0, +10) + seed, so each seed's score is level + seed and the mean
    over seeds 0..9 is level + 4.5 (sd of the seed scores 3.03)."""
    c = Collection()
    c.scenarios["Ant"] = {"switch": {"name": "switch", "rule": "fixed", "members": [
        {"name": "front", "mean": 400.0}, {"name": "hind", "mean": 500.0}]}}
    for seed in range(seeds):
        spread = [-10.0 + seed, 0.0 + seed, 10.0 + seed]
        c.runs.append(_final("picker", "switch", seed, [picker_level + x for x in spread], variant="paper", term=1))
        if reset_level is not None:
            c.runs.append(_final("picker", "switch", seed, [reset_level + x for x in spread], variant="original", term=1))
        c.runs.append(_final("member", "switch", seed, [400.0 + x for x in spread], member="front"))
        c.runs.append(_final("member", "switch", seed, [500.0 + x for x in spread], member="hind"))
        c.runs.append(_final("oracle", "switch", seed, [oracle_level + x for x in spread]))
    return c


def _table(c: Collection, role: str) -> "claims.pd.DataFrame":
    return claims.claims_table(c, selections_table(c.runs), Settings(), {"switch": role}, VARIANTS)


def _row(table, cid: str, level: str = "across runs", variant: str = "paper", role: str = "typical"):
    """The claim's typical-run row (the headline's question) at ``level``, or its ``role`` row."""
    return table[(table.claim_id == cid) & (table.level == level) & (table.variant == variant)
                 & (table.role == role)].iloc[0]


def _part(table, cid: str, part: str, role_of: str = ", typical run"):
    rows = table[(table.claim_id == cid) & (table.level == "across runs") & (table.role == "part")
                 & (table.part == part)]
    return rows[rows.quantity.str.endswith(role_of)].iloc[0] if role_of else rows[~rows.quantity.str.contains("typical")].iloc[0]


def test_c6_supported_when_the_picker_beats_both_members_and_80_percent_of_the_oracle() -> None:
    table = _table(_switching(picker_level=700.0, oracle_level=800.0), "switching")
    row = _row(table, "C6")
    # per seed s (episode means): picker 700 + s, hind 500 + s, 0.8 x oracle = 0.8 x (800 + s): every seed beats
    # all three on the same episodes, 10 of 10; the one-sided sign test needs 9 of 10 (P(Bin(10, 1/2) >= 9) = 0.011)
    assert row.verdict == "supported" and row.n == 10 and row.measurement == 1.0 and row.headline
    assert row.method == "sign test (exact)" and "no shape is assumed" in row.assumes
    assert row.ci_low > 0.5
    oracle = _part(table, "C6", "k1 - 0.8 oracle", role_of="")  # the mean of the paired differences, no interval
    assert oracle["mean"] == pytest.approx(60.9) and math.isnan(oracle.ci_low)
    assert oracle.method == "no valid interval for the mean"


def test_c6_on_three_seeds_needs_two_more_agreeing_seeds() -> None:
    # the same effect on 3 seeds: 3 of 3 has p = 1/8, and 5 of 5 (p = 1/32) is the first that decides
    table = _table(_switching(picker_level=700.0, oracle_level=800.0, seeds=3), "switching")
    row = _row(table, "C6")
    assert row.verdict == "inconclusive" and row.n_needed == 5
    assert row.needed.startswith("+2 agreeing seeds (beyond the bound) would decide it: supported at 5")
    mean = _row(table, "C6", role="claim")
    assert mean.verdict == "inconclusive" and math.isnan(mean.ci_low)
    assert mean.needed.startswith("no valid interval for the mean at n = 3")


def test_c6_not_supported_below_80_percent_of_the_oracle() -> None:
    row = _row(_table(_switching(picker_level=600.0, oracle_level=800.0), "switching"), "C6")
    # 600 + s - 0.8 (800 + s) < 0 on every seed: 10 of 10 not beyond, at alpha / 3 parts = 0.0167 (needs 9 of 10)
    assert row.verdict == "not supported" and row.measurement == 0.0 and row.ci_high < 0.5


def test_c6_without_an_oracle_is_inconclusive_and_says_why() -> None:
    c = _switching(picker_level=700.0, oracle_level=800.0)
    c.runs = [r for r in c.runs if r.kind != "oracle"]
    row = _row(_table(c, "switching"), "C6", role="claim")
    assert row.verdict == "inconclusive" and "oracle: true" in row.needed


def test_c7_compares_observe_current_with_its_observe_reset_twin() -> None:
    table = _table(_switching(picker_level=700.0, oracle_level=800.0, reset_level=450.0), "switching")
    row = _row(table, "C7", variant="original")
    assert row["mean"] == pytest.approx(250.0) and row.verdict == "supported"  # 700 + s - (450 + s) on every seed
    assert "C7" not in set(table[table.variant == "paper"].claim_id)  # judged once, on the reset variant's row


def test_c8_on_a_synergy_scenario_and_no_beyond_claims_elsewhere() -> None:
    c = _switching(picker_level=495.0, oracle_level=800.0)
    c.runs = [r for r in c.runs if r.kind != "oracle"]
    row = _row(_table(c, "synergy"), "C8")
    # picker 495 + s - hind 500 + s = -5 on every seed: 10 of 10 not beyond, at alpha / 2 parts (needs 9 of 10)
    assert row["mean"] == pytest.approx(-5.0) and row.verdict == "not supported"
    within = _row(_table(c, "synergy"), "C8", level="within run")
    # 30 episodes of 10 runs, paired episode by episode (each -5): Hoeffding on the fraction beyond, [0, 0.248]
    assert within.n == 30 and within.ci_low == 0.0 and within.ci_high == pytest.approx(0.248, abs=1e-3)
    assert within.verdict == "not supported" and "Hoeffding" in within.method
    assert not {"C6", "C7", "C8"} & set(_table(c, "fixed").claim_id)


def test_condition_match_table_by_hand() -> None:
    from picker.stats.tables import condition_match_table

    runs = []
    for seed, shares in enumerate([[1.0, 0.8], [0.6, 0.6], [0.9, 0.7]]):  # run means 0.9, 0.6, 0.8
        run = _final("picker", "switch", seed, [1.0, 2.0], variant="paper", term=1)
        run.condition_match = np.array(shares)
        runs.append(run)
    runs.append(_final("member", "switch", 0, [1.0, 2.0], member="front"))  # no condition_match: not in the table
    table = condition_match_table(runs, Settings())
    assert len(table) == 1
    row = table.iloc[0]
    assert row["mean"] == pytest.approx(0.7667, abs=1e-4) and row.n_seeds == 3 and row.n_episodes == 6
    # a share in [0, 1]: the betting interval of the seeds' means, in seed order (not a t interval)
    assert (row.ci_low, row.ci_high) == pytest.approx(betting_ci([0.9, 0.6, 0.8]))
