"""Scenario rules on hand-set checkpoint returns (see conftest.pendulum_summaries for the table)."""

from __future__ import annotations

import json

import pytest

from conftest import write_summary
from picker.agent import scenario as sc


def _pick(members):
    return {m["name"]: (m["seed"], m["step"], m["mean"]) for m in members}


def test_similar_picks_closest_to_lowest_best(pendulum_summaries):
    target, members = sc.build_similar(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"])
    assert target == -500.0  # bests: ppo -100, trpo -300, sac -500
    assert _pick(members) == {"ppo": (0, 2000, -400.0), "trpo": (0, 2000, -600.0), "sac": (0, 2000, -500.0)}
    assert members[0]["returns"] == [-401.0, -399.0]  # from evaluations.npz, row of step 2000


def test_differ_best_of_lead_and_fractions_of_it(pendulum_summaries):
    lead, members = sc.build_differ(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"], [3.0, 9.0])
    assert lead == -100.0
    # trpo (second best) near 3 * -100 = -300, sac near 9 * -100 = -900
    assert _pick(members) == {"ppo": (1, 3000, -100.0), "trpo": (0, 3000, -300.0), "sac": (1, 2000, -900.0)}


def test_differ_needs_one_fraction_per_other_algo(pendulum_summaries):
    with pytest.raises(sc.ScenarioError, match=r"fractions \[0.5\] must have one entry per non-leading algo"):
        sc.build_differ(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"], [0.5])


def test_missing_algo_is_named(pendulum_summaries):
    ppo_only = [p for p in pendulum_summaries if "ppo-" in str(p)]
    with pytest.raises(sc.ScenarioError, match=r"no checkpoints for algo\(s\) \['trpo'\]"):
        sc.build_similar(sc.candidates(ppo_only), ["ppo", "trpo"])


def test_missing_summary_file(tmp_path):
    with pytest.raises(sc.ScenarioError, match="does not exist"):
        sc.candidates([tmp_path / "nope" / "summary.json"])


def test_fixed_scenario_names_missing_member(tmp_path, pendulum_zips):
    path = write_summary(tmp_path / "external" / "zoo-ppo", "ppo", "mlp", 0, [(0, pendulum_zips["ppo"], 12.0)])
    members = sc.build_fixed([path], ["zoo-ppo"])
    assert members[0]["name"] == "zoo-ppo" and members[0]["source"] == "external"
    with pytest.raises(sc.ScenarioError, match="'zoo-sac', which has no external summary; available: \\['zoo-ppo'\\]"):
        sc.build_fixed([path], ["zoo-ppo", "zoo-sac"])


def test_cli_writes_scenario(tmp_path, pendulum_summaries):
    out = tmp_path / "similar.json"
    code = sc.main(["--name", "similar", "--rule", "similar", "--algos", "ppo", "trpo", "sac",
                    "--summaries", *map(str, pendulum_summaries), "--out", str(out)])
    assert code == 0
    record = json.loads(out.read_text())
    assert record["name"] == "similar" and [m["name"] for m in record["members"]] == ["ppo", "trpo", "sac"]
    for key in ("source", "algo", "arch", "seed", "step", "checkpoint", "normalization", "time_feature", "returns",
                "mean", "std"):
        assert key in record["members"][0]
