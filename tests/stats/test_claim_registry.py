"""The claims registry: a new claim is one new entry, evaluated by the same loop as C1..C8.

The fixture: one picker configuration (similar scenario, term 1) of five seeds, each with three final episodes
whose mean is 150, 130, 120, 110, 105 (seed 0..4), and a scenario whose two members' rewards are 100 and 110.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pandas as pd
import pytest

from picker.stats import claims
from picker.stats.claims import REGISTRY, Ask, Bound, Configuration, Returns, claim, claims_table, paired_values
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.tables import Settings, selections_table

SEED_MEANS = (150.0, 130.0, 120.0, 110.0, 105.0)
TOY_WORDS = "The picker's return is above 100"


def _collection() -> Collection:
    c = Collection()
    c.scenarios["Ant"] = {"similar": {"name": "similar", "rule": "similar", "members": [
        {"name": "ppo", "mean": 100.0}, {"name": "sac", "mean": 110.0}]}}
    for seed, mean in enumerate(SEED_MEANS):
        c.runs.append(Run("pipeline", "Ant", "picker", "similar/paper/k1", scenario="similar", variant="paper", term=1,
                          seed=seed, final_returns=np.array([mean - 4.0, mean, mean + 4.0])))
    return c


def _toy_registry() -> dict[str, claims.Claim]:
    """The shipped claims and one toy claim, registered in a copy: the shipped registry is left as it is."""
    registry = dict(REGISTRY)

    @claim("T1", TOY_WORDS, registry=registry)
    def above_100(x: Configuration) -> Iterator[Ask]:
        yield Returns(question="most runs return more than 100, at every term", bound=Bound("above", low=100.0),
                      parts=[(f"k{t}", paired_values([x.by_term[t]])) for t in x.terms], uses=x.runs(x.terms),
                      detail=f"the picker's return; terms {x.terms}; above 100")

    return registry


def _table(registry=REGISTRY) -> pd.DataFrame:
    c = _collection()
    return claims_table(c, selections_table(c.runs), Settings(), {}, registry=registry)


def test_a_toy_claim_is_one_registry_entry() -> None:
    registry = _toy_registry()
    assert "T1" not in REGISTRY and list(registry)[-1] == "T1"
    table = _table(registry)
    toy = table[table.claim_id == "T1"]
    # both levels, each with the mean row (an estimate) and the typical-run row, as every return claim has
    assert sorted(zip(toy.level, toy.role)) == [("across runs", "claim"), ("across runs", "typical"),
                                                ("within run", "claim"), ("within run", "typical")]
    assert set(toy.claim) == {TOY_WORDS}
    head = toy[toy.headline]
    assert len(head) == 1
    row = head.iloc[0]
    # across runs, one value per seed: all 5 seed means are above 100, and the sign test decides at 5 when all 5
    # agree (one-sided p = 1/32 < 0.05)
    assert (row.level, row.role, row.n, row.unit) == ("across runs", "typical", 5, "seeds")
    assert row.measurement == 1.0 and row.verdict == "supported"
    assert row.question == "most runs return more than 100, at every term"
    assert row["mean"] == np.mean(SEED_MEANS)  # 123
    assert row.configurations == 1  # one configuration: the picker at k1
    mean_row = toy[(toy.level == "across runs") & (toy.role == "claim")].iloc[0]
    assert mean_row.measurement == 123.0 and mean_row.verdict == "inconclusive"  # no interval of a mean of returns
    # within run: the 15 episodes of the 5 runs pooled, all above 100 (the lowest is seed 4's 105 - 4 = 101)
    within = toy[(toy.level == "within run") & (toy.role == "typical")].iloc[0]
    assert within.n == 15 and within.measurement == 1.0


def test_the_toy_claim_leaves_the_shipped_claims_rows_as_they_were() -> None:
    shipped = _table()
    assert set(shipped.claim_id) == {"C1", "C2"}  # C1: the members' rewards; C2: term 1 (no selections recorded)
    with_toy = _table(_toy_registry())
    pd.testing.assert_frame_equal(with_toy[with_toy.claim_id != "T1"].reset_index(drop=True),
                                  shipped.reset_index(drop=True))


def test_a_claim_id_is_registered_once() -> None:
    with pytest.raises(ValueError, match="'C1' is registered twice"):
        claim("C1", "again", registry=dict(REGISTRY))(lambda x: iter(()))
